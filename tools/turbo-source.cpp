// turbo-source: blade in, layer stack out: per layer the O-grid and the boundary ribs, and the
// Delaunay source mesh on the source layer.

#include "cli.h"

#include "turbo/blade_io.h"
#include "turbo/source.h"
#include "turbo/stack_io.h"

#include <chrono>
#include <cstdio>

int main(int argc, char** argv) {
    return turbo::cli::run("turbo-source", [&] {
        namespace po = boost::program_options;
        turbo::cli::Common common;
        turbo::SourceOptions o;
        std::string input, output, ogrid = "120x10", first_cell = "0.002", inlet, outlet;
        po::options_description opts("turbo-source options");
        opts.add_options()
            ("input,i", po::value(&input), "blade file (.blade or BladeGen .inf); also the first argument")
            ("output,o", po::value(&output), "stack file (.om; default stdout)")
            ("layers", po::value(&o.layers)->default_value(o.layers), "number of layers, hub and shroud included")
            ("cluster", po::value(&o.cluster)->default_value(o.cluster),
             "first layer spacing at both endwalls as a span fraction (0: uniform)")
            ("ogrid", po::value(&ogrid)->default_value(ogrid), "O-grid nodes NIxNJ: around the blade x off the wall")
            ("first-cell", po::value(&first_cell)->default_value(first_cell),
             "first O-grid cell height: a fraction of the chord, or a length with a unit (e.g. 0.1mm)")
            ("growth", po::value(&o.ogrid.growth)->default_value(o.ogrid.growth), "O-grid cell height ratio")
            ("source-nodes", po::value(&o.source_nodes)->default_value(o.source_nodes),
             "target node count of the source mesh, O-grid ring excluded")
            ("source-span", po::value(&o.source_span)->default_value(o.source_span),
             "span fraction of the source layer (the nearest layer is used)")
            ("inlet", po::value(&inlet), "axial position of the inlet (metres, or with a unit); "
             "default half the largest axial chord upstream of the blade")
            ("outlet", po::value(&outlet), "axial position of the outlet; default likewise downstream")
            ("periodic-angle-limit", po::value(&o.periodic_angle_limit)->default_value(o.periodic_angle_limit),
             "largest angle (deg) from the axial direction of the periodic ribs' straight parts")
            ("grading", po::value(&o.grading)->default_value(o.grading),
             "growth rate of the source triangles' size away from the O-grid")
            ("min-angle", po::value(&o.min_angle)->default_value(o.min_angle),
             "refinement bound on the source triangles' smallest angle (deg)");
        opts.add(turbo::cli::common_options(common));
        po::positional_options_description pos;
        pos.add("input", 1);
        if (!turbo::cli::parse("turbo-source", "BLADE [options] > stack.om", argc, argv, opts,
                               common, pos))
            return 0;
        if (input.empty()) throw turbo::cli::UsageError("no blade file given");
        {
            int ni = 0, nj = 0;
            char x = 0, extra = 0;
            if (std::sscanf(ogrid.c_str(), "%d%c%d%c", &ni, &x, &nj, &extra) != 3 || x != 'x')
                throw turbo::cli::UsageError("--ogrid: expected NIxNJ, e.g. 120x10, got '" + ogrid + "'");
            o.ogrid.ni = ni;
            o.ogrid.nj = nj;
        }
        const auto fc = turbo::cli::parse_length(first_cell, "--first-cell");
        o.ogrid.first_cell = fc.first;
        o.ogrid.first_cell_absolute = fc.second;
        if (!inlet.empty()) o.inlet = turbo::cli::parse_length(inlet, "--inlet").first;
        if (!outlet.empty()) o.outlet = turbo::cli::parse_length(outlet, "--outlet").first;
        turbo::cli::check_binary_stdout(output, "a stack");

        const auto t0 = std::chrono::steady_clock::now();
        const turbo::BladeSurface blade(turbo::read_blade(input));
        turbo::SourceReport report;
        const turbo::LayerStack stack = turbo::build_source(blade, o, &report);
        turbo::cli::write_output(output, [&](std::ostream& out) { turbo::write_stack(out, stack); });
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!common.quiet)
            for (const std::string& n : report.notes) std::cerr << "turbo-source: note: " << n << "\n";
        if (common.verbose) {
            std::fprintf(stderr,
                         "turbo-source: %d layers, O-grid %dx%d, source layer %d: %d nodes "
                         "(ring excluded), %d triangles, angles %.2f..%.2f deg, min tau %.4f; "
                         "O-grid quads %.2f..%.2f deg, min Jacobian ratio %.3f; "
                         "inlet z = %g m, outlet z = %g m; %.3f s\n",
                         o.layers, o.ogrid.ni, o.ogrid.nj, report.source_layer, report.source_nodes,
                         report.triangles, report.min_angle, report.max_angle, report.min_tau,
                         report.ogrid_min_angle, report.ogrid_max_angle,
                         report.ogrid_min_jacobian_ratio, report.inlet, report.outlet, seconds);
        }
        return 0;
    });
}
