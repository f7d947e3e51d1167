// turbo-plot: pictures of a stack's layers (PNG, SVG or PDF), tau histograms, min tau
// profiles, and curves from a table (the scaling benchmark).

#include "cli.h"

#include "turbo/plot.h"
#include "turbo/stack_io.h"

#include "turbo/error.h"

#include <cmath>
#include <fstream>
#include <sstream>

namespace {

// Whether the whole of \p w is a finite number (in \p d).
bool parse_number(const std::string& w, double& d) {
    std::size_t used = 0;
    try {
        d = std::stod(w, &used);
    } catch (const std::exception&) {
        return false;
    }
    return used == w.size() && std::isfinite(d);
}

// A whitespace-separated table: '#' comment lines, a header naming the columns, then rows of
// numbers; the first column is x, every other one a curve named by its header.
std::vector<turbo::Curve> read_curves(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw turbo::IOError("cannot open " + path);
    std::vector<turbo::Curve> curves;
    std::string line;
    int number = 0;
    bool header = false;
    while (std::getline(in, line)) {
        ++number;
        std::istringstream ss(line);
        std::vector<std::string> words;
        for (std::string w; ss >> w;) words.push_back(w);
        if (words.empty() || words.front().front() == '#') continue;
        const std::string at = path + ":" + std::to_string(number) + ": ";
        if (!header) {
            if (words.size() < 2)
                throw turbo::InvalidInputError(at + "the header needs an x column and at least one curve");
            bool numbers = true;
            double d = 0.0;
            for (const std::string& w : words) numbers = numbers && parse_number(w, d);
            if (numbers) throw turbo::InvalidInputError(at + "expected a header naming the columns, found numbers");
            for (std::size_t i = 1; i < words.size(); ++i) curves.push_back({words[i], {}, {}});
            header = true;
            continue;
        }
        if (words.size() != curves.size() + 1)
            throw turbo::InvalidInputError(at + "expected " + std::to_string(curves.size() + 1) + " values, found " +
                                           std::to_string(words.size()));
        std::vector<double> v;
        for (const std::string& w : words) {
            double d = 0.0;
            if (!parse_number(w, d)) throw turbo::InvalidInputError(at + "'" + w + "' is not a number");
            v.push_back(d);
        }
        for (std::size_t i = 0; i < curves.size(); ++i) {
            curves[i].x.push_back(v[0]);
            curves[i].y.push_back(v[i + 1]);
        }
    }
    if (!header) throw turbo::InvalidInputError(path + ": no header line");
    if (curves.front().x.empty()) throw turbo::InvalidInputError(path + ": no rows");
    return curves;
}

}  // namespace

int main(int argc, char** argv) {
    return turbo::cli::run("turbo-plot", [&] {
        namespace po = boost::program_options;
        turbo::cli::Common common;
        std::vector<std::string> inputs, labels, references;
        std::string output, layers = "0", zoom;
        bool profile = false;
        std::string table;
        turbo::CurveAxes axes;
        turbo::PlotOptions o;
        po::options_description opts("turbo-plot options");
        // clang-format off
        opts.add_options()
            ("input,i", po::value(&inputs), "stack file (.om; default stdin); --profile: one or more")
            ("output,o", po::value(&output), "picture file: .png, .svg or .pdf (required)")
            ("layers,l", po::value(&layers)->default_value(layers),
             "layers to draw side by side: comma-separated indices, 'hub', 'mid', 'tip' or 'all'")
            ("two-pitches", po::bool_switch(&o.two_pitches), "draw the passage twice, one pitch apart")
            ("zoom", po::value(&zoom), "a window round one edge: le (leading) or te (trailing)")
            ("zoom-size", po::value(&o.zoom_size)->default_value(o.zoom_size),
             "--zoom: the window's half-width as a part of the chord")
            ("histogram", po::bool_switch(&o.histogram), "tau histograms of the layers instead")
            ("ribs-only", po::bool_switch(&o.ribs_only), "only the ribs and the blade")
            ("background", po::bool_switch(&o.background),
             "overlay the background blocks of turbo-map's background method")
            ("width", po::value(&o.width)->default_value(o.width), "picture width, pixels")
            ("height", po::value(&o.height)->default_value(o.height), "picture height, pixels")
            ("title", po::value(&o.title), "a title line")
            ("profile", po::bool_switch(&profile), "min tau against span, one line per input stack")
            ("label", po::value(&labels), "--profile: the legend of each input in turn (default its file name)")
            ("reference", po::value(&references), "--profile: a dashed reference line VALUE:LABEL (repeatable)")
            ("curves", po::value(&table),
             "curves from a table instead: whitespace-separated columns, '#' comments, a header of names, "
             "the first column x, one curve per other column")
            ("x-label", po::value(&axes.x_label), "--curves: the x axis' label")
            ("y-label", po::value(&axes.y_label), "--curves: the y axis' label")
            ("log-x", po::bool_switch(&axes.log_x), "--curves: x in decades")
            ("log-y", po::bool_switch(&axes.log_y), "--curves: y in decades");
        // clang-format on
        opts.add(turbo::cli::common_options(common));
        po::positional_options_description pos;
        pos.add("input", -1);
        if (!turbo::cli::parse("turbo-plot",
                               "[-i stack.om] -o picture.png [--layers 0,25,50] | --profile A.om B.om ... -o p.png | "
                               "--curves T.tsv -o p.png",
                               argc, argv, opts, common, pos))
            return 0;
        if (output.empty()) throw turbo::cli::UsageError("-o PICTURE is required");
        if (!zoom.empty() && zoom != "le" && zoom != "te")
            throw turbo::cli::UsageError("--zoom: expected le or te, got '" + zoom + "'");
        o.zoom = zoom.empty() ? 0 : zoom[0] == 'l' ? 'l' : 't';
        if (!table.empty()) {
            if (!inputs.empty() || profile) throw turbo::cli::UsageError("--curves takes no stack");
            const std::vector<turbo::Curve> curves = read_curves(table);
            turbo::cli::write_picture(output,
                                      [&](const std::string& tmp) { turbo::plot_curves(curves, axes, tmp, o); });
            return 0;
        }
        if (profile) {
            if (inputs.empty()) throw turbo::cli::UsageError("--profile: give the stacks to compare");
            if (labels.size() > inputs.size()) throw turbo::cli::UsageError("--label: more labels than inputs");
            std::vector<turbo::Profile> profiles;
            for (std::size_t n = 0; n < inputs.size(); ++n)
                profiles.push_back(turbo::min_tau_profile(turbo::read_stack_file(inputs[n]),
                                                          n < labels.size() ? labels[n] : inputs[n]));
            std::vector<turbo::ReferenceLine> refs;
            for (const std::string& r : references) {
                const auto colon = r.find(':');
                double v = 0.0;
                if (!parse_number(r.substr(0, colon), v))
                    throw turbo::cli::UsageError("--reference: expected VALUE:LABEL, got '" + r + "'");
                refs.push_back({v, colon == std::string::npos ? "" : r.substr(colon + 1)});
            }
            turbo::cli::write_picture(output,
                                      [&](const std::string& tmp) { turbo::plot_profiles(profiles, refs, tmp, o); });
            return 0;
        }
        if (inputs.size() > 1) throw turbo::cli::UsageError("one input stack (several only with --profile)");
        const turbo::LayerStack stack = turbo::read_stack_file(inputs.empty() ? "" : inputs.front());
        std::vector<int> list;
        std::stringstream ss(layers);
        std::string item;
        const int last = stack.layer_count() - 1;
        while (std::getline(ss, item, ',')) {
            if (item == "hub")
                list.push_back(0);
            else if (item == "mid")
                list.push_back(last / 2);
            else if (item == "tip")
                list.push_back(last);
            else if (item == "all")
                for (int k = 0; k <= last; ++k) list.push_back(k);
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
        turbo::cli::write_picture(output, [&](const std::string& tmp) { turbo::plot_layers(stack, list, tmp, o); });
        return 0;
    });
}
