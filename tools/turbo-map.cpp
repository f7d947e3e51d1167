// turbo-map: give every layer the source layer's interior nodes, so that all layers share the
// source mesh's topology.

#include "cli.h"

#include "turbo/map.h"
#include "turbo/stack_io.h"

#include <chrono>
#include <cstdio>

int main(int argc, char** argv) {
    return turbo::cli::run("turbo-map", [&] {
        namespace po = boost::program_options;
        turbo::cli::Common common;
        turbo::MapOptions o;
        std::string input, output, method = turbo::map_method_name(o.method);
        po::options_description opts("turbo-map options");
        // clang-format off
        opts.add_options()
            ("input,i", po::value(&input), "stack file (.om; default stdin); also the first argument")
            ("output,o", po::value(&output), "stack file (.om; default stdout)")
            ("method", po::value(&method)->default_value(method),
             "background: the paper's six background blocks and bilinear cells, every layer from "
             "the source layer; patched: background, then the patches around inverted triangles "
             "re-solved as harmonic maps with the source layer's mean-value weights; harmonic: "
             "the boundary displacement extended by a mean-value Laplace solve, layer by layer "
             "outward from the source layer")
            ("from-layer", po::value(&o.from_layer)->default_value(-1),
             "layer to map from (-1: the source layer)")
            ("steps", po::value(&o.tuning.steps)->default_value(o.tuning.steps),
             "harmonic: sub-steps per layer");
        // clang-format on
        opts.add(turbo::cli::common_options(common));
        po::positional_options_description pos;
        pos.add("input", 1);
        if (!turbo::cli::parse("turbo-map", "[stack.om] [--method background|patched|harmonic] > mapped.om", argc, argv,
                               opts, common, pos))
            return 0;
        o.method = turbo::map_method(method);
        o.threads = common.threads;
        turbo::cli::check_binary_stdout(output, "a stack");
        turbo::cli::check_output_folder(output);
        const auto t0 = std::chrono::steady_clock::now();
        turbo::LayerStack stack = turbo::read_stack_file(input);
        turbo::MapReport report;
        turbo::map_layers(stack, o, &report);
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        int inverted_layers = 0, inverted = 0, outside = 0, folded = 0;
        double min_tau = 1.0;
        for (std::size_t k = 0; k < report.inverted.size(); ++k) {
            inverted_layers += report.inverted[k] > 0;
            inverted += report.inverted[k];
            outside += report.outside[k];
            folded += report.folded[k];
            min_tau = std::min(min_tau, report.min_tau[k]);
        }
        turbo::cli::write_output(output, [&](std::ostream& out) { turbo::write_stack(out, stack); });
        // What is wrong with the result is said even with -q: a stack with inverted cells is
        // never written silently.
        if (outside > 0)
            std::cerr << "turbo-map: note: " << outside
                      << " interior nodes lie outside their layer's domain after mapping\n";
        if (inverted > 0)
            std::cerr << "turbo-map: note: " << inverted << " inverted triangles on " << inverted_layers
                      << " layers after mapping (smoothing repairs them); min tau " << min_tau << "\n";
        if (common.verbose) {
            std::fprintf(stderr,
                         "turbo-map: %s mapping of %d layers from layer %d: min tau %.4f, "
                         "%d inverted triangles, %d folded background cells; %.3f s\n",
                         method.c_str(), stack.layer_count(), o.from_layer < 0 ? stack.source_layer : o.from_layer,
                         min_tau, inverted, folded, seconds);
            for (std::size_t k = 0; k < report.inverted.size(); ++k)
                std::fprintf(
                    stderr, "turbo-map: layer %3zu%s: min tau %8.4f, %4d inverted, %d folded background cells\n", k,
                    report.mapped[k] ? "" : " (kept)", report.min_tau[k], report.inverted[k], report.folded[k]);
        }
        return 0;
    });
}
