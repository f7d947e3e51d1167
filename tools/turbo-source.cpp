// turbo-source: blade in, layer stack out: per layer the O-grid and the boundary ribs, and the
// Delaunay source mesh on the source layer.

#include "cli.h"

#include "turbo/blade_io.h"
#include "turbo/source.h"
#include "turbo/stack_io.h"

#include <chrono>
#include <cstdio>
#include <string>

int main(int argc, char** argv) {
    return turbo::cli::run("turbo-source", [&] {
        namespace po = boost::program_options;
        turbo::cli::Common common;
        turbo::SourceOptions o;
        std::string input, output;
        turbo::cli::SourceFlags flags;
        po::options_description opts("turbo-source options");
        // clang-format off
        opts.add_options()
            ("input,i", po::value(&input), "blade file (.blade or BladeGen .inf); also the first argument")
            ("output,o", po::value(&output), "stack file (.om; default stdout)");
        // clang-format on
        opts.add(turbo::cli::source_options(o, flags, "source options"));
        opts.add(turbo::cli::common_options(common));
        po::positional_options_description pos;
        pos.add("input", 1);
        if (!turbo::cli::parse("turbo-source", "BLADE [options] > stack.om", argc, argv, opts, common, pos)) return 0;
        if (input.empty()) throw turbo::cli::UsageError("no blade file given");
        turbo::cli::finish_source_options(o, flags);
        turbo::cli::check_binary_stdout(output, "a stack");

        const auto t0 = std::chrono::steady_clock::now();
        const turbo::BladeSurface blade(turbo::cli::read_blade("turbo-source", input, common.quiet));
        turbo::SourceReport report;
        o.threads = common.threads;
        const turbo::LayerStack stack = turbo::build_source(blade, o, &report);
        turbo::cli::write_output(output, [&](std::ostream& out) { turbo::write_stack(out, stack); });
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!common.quiet) turbo::cli::source_notes("turbo-source", report);
        if (common.verbose) {
            std::fprintf(stderr,
                         "turbo-source: %d layers, O-grid %dx%d, source layer %d: %d nodes "
                         "(ring excluded), %d triangles, angles %.2f..%.2f deg, min tau %.4f; "
                         "O-grid quads %.2f..%.2f deg, min Jacobian ratio %.3f, room to the ribs %.3f "
                         "of the source layer's%s; inlet z = %g m, outlet z = %g m; %.3f s\n",
                         o.layers, o.ogrid.ni, o.ogrid.nj, report.source_layer, report.source_nodes, report.triangles,
                         report.min_angle, report.max_angle, report.min_tau, report.ogrid_min_angle,
                         report.ogrid_max_angle, report.ogrid_min_jacobian_ratio, report.ogrid_squeeze,
                         report.ogrid_squeeze_layer >= 0
                             ? (" (layer " + std::to_string(report.ogrid_squeeze_layer) + ")").c_str()
                             : "",
                         report.inlet, report.outlet, seconds);
        }
        return 0;
    });
}
