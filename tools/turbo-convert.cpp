// turbo-convert: a stack to one layer as OFF, to every layer as OFF files, or to .om (a
// lossless copy).

#include "cli.h"

#include "turbo/stack_io.h"

#include <cstdio>

int main(int argc, char** argv) {
    return turbo::cli::run("turbo-convert", [&] {
        namespace po = boost::program_options;
        turbo::cli::Common common;
        std::string input, output, all;
        int layer = -1;
        turbo::OffOptions off;
        po::options_description opts("turbo-convert options");
        // clang-format off
        opts.add_options()
            ("input,i", po::value(&input), "stack file (.om; default stdin)")
            ("output,o", po::value(&output), "output: LAYER.off with --layer, or STACK.om (default stdout)")
            ("layer", po::value(&layer), "the layer to write as OFF")
            ("all-layers", po::value(&all), "write every layer as DIR/layer_000.off, layer_001.off, ...")
            ("ogrid", po::bool_switch(&off.ogrid), "OFF output includes the O-grid quads");
        // clang-format on
        opts.add(turbo::cli::common_options(common));
        if (!turbo::cli::parse("turbo-convert",
                               "[-i STACK.om] (-o LAYER.off --layer K | --all-layers DIR | -o COPY.om)", argc, argv,
                               opts, common))
            return 0;
        auto ext = [](const std::string& p) {
            std::string e = std::filesystem::path(p).extension().string();
            for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
            return e;
        };
        if (!all.empty() && (layer >= 0 || !output.empty()))
            throw turbo::cli::UsageError("--all-layers goes without -o and --layer");
        if (layer >= 0 && !output.empty() && ext(output) != ".off")
            throw turbo::cli::UsageError("--layer writes OFF: give -o LAYER.off");
        if (layer < 0 && all.empty() && !output.empty() && ext(output) != ".om")
            throw turbo::cli::UsageError("-o " + output + ": give --layer K for OFF output, or a .om file");
        if (layer < 0 && all.empty()) turbo::cli::check_binary_stdout(output, "a stack");
        std::error_code ec;
        if (!all.empty() && !std::filesystem::is_directory(all, ec)) throw turbo::IOError(all + ": no such folder");
        const turbo::LayerStack stack = turbo::read_stack_file(input);
        if (!all.empty()) {
            // Check every layer first so that nothing is written for a stack that cannot be.
            for (int k = 0; k < stack.layer_count(); ++k)
                if (!stack.layer(k).interior_set)
                    throw turbo::InvalidInputError("layer " + std::to_string(k) +
                                                   "'s interior nodes are unset: map the stack first (turbo-map)");
            for (int k = 0; k < stack.layer_count(); ++k) {
                char name[32];
                std::snprintf(name, sizeof name, "layer_%03d.off", k);
                turbo::write_file_atomically((std::filesystem::path(all) / name).string(),
                                             [&](std::ostream& out) { turbo::write_layer_off(out, stack, k, off); });
            }
            return 0;
        }
        if (layer >= 0) {
            turbo::cli::write_output(output,
                                     [&](std::ostream& out) { turbo::write_layer_off(out, stack, layer, off); });
            return 0;
        }
        turbo::cli::write_output(output, [&](std::ostream& out) { turbo::write_stack(out, stack); });
        return 0;
    });
}
