// turbo-plot: pictures of a stack's layers (PNG, SVG or PDF) and tau histograms.

#include "cli.h"

#include "turbo/plot.h"
#include "turbo/stack_io.h"

#include <sstream>

int main(int argc, char** argv) {
    return turbo::cli::run("turbo-plot", [&] {
        namespace po = boost::program_options;
        turbo::cli::Common common;
        std::string input, output, layers = "0";
        turbo::PlotOptions o;
        po::options_description opts("turbo-plot options");
        opts.add_options()
            ("input,i", po::value(&input), "stack file (.om; default stdin)")
            ("output,o", po::value(&output), "picture file: .png, .svg or .pdf (required)")
            ("layers,l", po::value(&layers)->default_value(layers),
             "layers to draw side by side: comma-separated indices, 'hub', 'mid', 'tip' or 'all'")
            ("two-pitches", po::bool_switch(&o.two_pitches), "draw the passage twice, one pitch apart")
            ("histogram", po::bool_switch(&o.histogram), "tau histograms of the layers instead")
            ("ribs-only", po::bool_switch(&o.ribs_only), "only the ribs and the blade")
            ("background", po::bool_switch(&o.background),
             "overlay the background blocks of turbo-map's background method")
            ("width", po::value(&o.width)->default_value(o.width), "picture width, pixels")
            ("height", po::value(&o.height)->default_value(o.height), "picture height, pixels")
            ("title", po::value(&o.title), "a title line");
        opts.add(turbo::cli::common_options(common));
        if (!turbo::cli::parse("turbo-plot", "[-i stack.om] -o picture.png [--layers 0,25,50]",
                               argc, argv, opts, common))
            return 0;
        if (output.empty()) throw turbo::cli::UsageError("-o PICTURE is required");
        const turbo::LayerStack stack = turbo::read_stack_file(input);
        std::vector<int> list;
        std::stringstream ss(layers);
        std::string item;
        const int last = stack.layer_count() - 1;
        while (std::getline(ss, item, ',')) {
            if (item == "hub") list.push_back(0);
            else if (item == "mid") list.push_back(last / 2);
            else if (item == "tip") list.push_back(last);
            else if (item == "all") for (int k = 0; k <= last; ++k) list.push_back(k);
            else {
                try {
                    std::size_t pos = 0;
                    const int k = std::stoi(item, &pos);
                    if (pos != item.size()) throw std::invalid_argument(item);
                    list.push_back(k);
                } catch (const std::exception&) {
                    throw turbo::cli::UsageError("--layers: '" + item + "' is not a layer");
                }
            }
        }
        // Cairo writes the file itself: draw to a temporary name beside it, then rename.
        const std::filesystem::path out(output);
        const std::filesystem::path dir = out.has_parent_path() ? out.parent_path() : ".";
        std::error_code ec;
        if (!std::filesystem::is_directory(dir, ec))
            throw turbo::IOError(output + ": the folder " + dir.string() + " does not exist");
        const std::filesystem::path tmp =
            dir / ("." + out.stem().string() + ".tmp." + std::to_string(::getpid()) + out.extension().string());
        try {
            turbo::plot_layers(stack, list, tmp.string(), o);
            std::filesystem::rename(tmp, out);
        } catch (...) {
            std::filesystem::remove(tmp, ec);
            throw;
        }
        return 0;
    });
}
