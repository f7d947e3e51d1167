// turbo-smooth: the paper's optimization-based smoothing of every layer of a stack, or of a
// plain planar OFF triangle mesh (its boundary fixed).

#include "cli.h"

#include "turbo/off_io.h"
#include "turbo/smooth.h"
#include "turbo/stack_io.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace {

// The planar triangle mesh of an OFF file: every face a triangle, every z the same.
turbo::PlanarMesh planar(const turbo::PolyMesh& poly, const std::string& name) {
    turbo::PlanarMesh m;
    double size = 0.0;
    for (const auto& p : poly.points) size = std::max(size, p.cwiseAbs().maxCoeff());
    for (std::size_t v = 0; v < poly.points.size(); ++v) {
        const auto& p = poly.points[v];
        if (std::abs(p.z() - poly.points.front().z()) > 1e-12 * std::max(size, 1e-300))
            throw turbo::InvalidInputError(name + ": vertex " + std::to_string(v) +
                                           " is off the plane z = const of vertex 0: turbo-smooth takes planar "
                                           "meshes (and stacks for layers on surfaces of revolution)");
        m.points.emplace_back(p.x(), p.y());
    }
    for (std::size_t f = 0; f < poly.faces.size(); ++f) {
        const auto& face = poly.faces[f];
        if (face.size() != 3)
            throw turbo::InvalidInputError(name + ": face " + std::to_string(f) + " has " +
                                           std::to_string(face.size()) +
                                           " vertices: turbo-smooth takes triangle meshes");
        m.triangles.push_back({face[0], face[1], face[2]});
    }
    try {
        turbo::check_planar_mesh(m);
    } catch (const turbo::InvalidInputError& e) {
        throw turbo::InvalidInputError(name + ": " + e.what());
    }
    return m;
}

void log_layer(const turbo::SmoothReport& r) {
    std::fprintf(stderr,
                 "turbo-smooth: layer %3d: %3d sweeps, %6d moves (%d periodic, %d sliding), min tau %8.4f -> %8.4f, "
                 "inverted %3d -> %3d, %d empty kernels\n",
                 r.layer, r.sweeps, r.moves, r.periodic_moves, r.slide_moves, r.min_tau_before, r.min_tau_after,
                 r.inverted_before, r.inverted_after, r.empty_kernels);
    if (!r.empty_kernel_nodes.empty()) {
        std::string list;
        for (int v : r.empty_kernel_nodes) list += " " + std::to_string(v);
        std::fprintf(stderr, "turbo-smooth: layer %3d: empty kernels at vertices%s\n", r.layer, list.c_str());
    }
}

}  // namespace

int main(int argc, char** argv) {
    return turbo::cli::run("turbo-smooth", [&] {
        namespace po = boost::program_options;
        turbo::cli::Common common;
        std::string input, output;
        bool warm = false;
        turbo::cli::SmoothFlags flags;
        turbo::SmoothOptions o;
        po::options_description opts("turbo-smooth options");
        // clang-format off
        opts.add_options()
            ("input,i", po::value(&input), "stack (.om) or planar OFF triangle mesh; default stdin; also the first argument")
            ("output,o", po::value(&output), "output in the input's format (default stdout)")
            ("warm-start", po::bool_switch(&warm),
             "a stack just mapped: smooth outward from the source layer, each layer starting from its points moved "
             "by its neighbour's smoothing displacement (what turbo-advance --advance 0 does)");
        // clang-format on
        opts.add(turbo::cli::smoothing_options(o, flags, "smoothing options"));
        opts.add(turbo::cli::common_options(common));
        po::positional_options_description pos;
        pos.add("input", 1);
        if (!turbo::cli::parse("turbo-smooth",
                               "[stack.om | mesh.off] [-o OUT] [--iterations N] [--tolerance T] "
                               "[--no-periodic] [--no-slide] [--threads N]",
                               argc, argv, opts, common, pos))
            return 0;
        turbo::cli::finish_smoothing_options(o, flags, common);
        turbo::cli::check_output_folder(output);
        const auto t0 = std::chrono::steady_clock::now();
        const turbo::cli::Input data = turbo::cli::read_input(input);
        auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
        if (data.is_off()) {
            if (warm) throw turbo::cli::UsageError("--warm-start needs a stack (.om), not an OFF mesh");
            std::istringstream in(data.bytes);
            turbo::PolyMesh poly = turbo::read_off(in, data.name);
            turbo::PlanarMesh mesh = planar(poly, data.name);
            const turbo::SmoothReport r = turbo::smooth_planar(mesh, o);
            for (std::size_t v = 0; v < mesh.points.size(); ++v) {
                poly.points[v].x() = mesh.points[v].x();
                poly.points[v].y() = mesh.points[v].y();
            }
            turbo::cli::write_output(output, [&](std::ostream& out) { turbo::write_off(out, poly); });
            if (r.inverted_after > 0)
                std::cerr << "turbo-smooth: note: " << data.name << ": " << r.inverted_after
                          << " inverted triangles remain after smoothing; min tau " << r.min_tau_after << "\n";
            if (common.verbose) {
                std::fprintf(stderr,
                             "turbo-smooth: %s: %d interior nodes, %d sweeps, %d moves, min tau %.4f -> %.4f, "
                             "inverted %d -> %d, %d empty kernels; %.3f s\n",
                             data.name.c_str(), r.movable, r.sweeps, r.moves, r.min_tau_before, r.min_tau_after,
                             r.inverted_before, r.inverted_after, r.empty_kernels, seconds());
            }
            return 0;
        }
        if (!data.is_stack())
            throw turbo::InvalidInputError(data.name + ": neither a libturbo stack (.om) nor an OFF mesh");
        turbo::cli::check_binary_stdout(output, "a stack");
        turbo::LayerStack stack = turbo::read_stack_bytes(data.bytes, data.name);
        const std::vector<turbo::SmoothReport> reps =
            warm ? turbo::smooth_layers_outward(stack, o) : turbo::smooth_layers(stack, o);
        turbo::cli::write_output(output, [&](std::ostream& out) { turbo::write_stack(out, stack); });
        int inverted = 0, inverted_layers = 0, unset = 0, sweeps = 0, moves = 0;
        double before = 1.0, after = 1.0;
        for (const auto& r : reps) {
            if (!r.smoothed) {
                ++unset;
                continue;
            }
            inverted += r.inverted_after;
            inverted_layers += r.inverted_after > 0;
            sweeps += r.sweeps;
            moves += r.moves;
            before = std::min(before, r.min_tau_before);
            after = std::min(after, r.min_tau_after);
        }
        // What is wrong with the result is said even with -q.
        if (unset > 0)
            std::cerr << "turbo-smooth: note: " << unset
                      << " layers have no interior nodes (map them first: turbo-map)\n";
        if (inverted > 0)
            std::cerr << "turbo-smooth: note: " << inverted << " inverted triangles remain on " << inverted_layers
                      << " layers after smoothing; min tau " << after << "\n";
        if (common.verbose) {
            std::fprintf(stderr, "turbo-smooth: %d layers, %d sweeps, %d moves: min tau %.4f -> %.4f; %.3f s\n",
                         stack.layer_count() - unset, sweeps, moves, before, after, seconds());
            for (const auto& r : reps)
                if (r.smoothed) log_layer(r);
        }
        return 0;
    });
}
