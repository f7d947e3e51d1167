// turbo: the driver. `turbo mesh BLADE -o OUT.om` runs the whole method in one process:
// source (turbo-source), layer advancing with mapping and smoothing (turbo-advance), then
// smoothing and swapping until neither changes anything (turbo-swap --with-smoothing). The
// same stages through the single tools give the same bytes.

#include "cli.h"

#include "turbo/advance.h"
#include "turbo/blade_io.h"
#include "turbo/extrude.h"
#include "turbo/improve.h"
#include "turbo/map.h"
#include "turbo/quality.h"
#include "turbo/refine.h"
#include "turbo/smooth.h"
#include "turbo/source.h"
#include "turbo/stack_io.h"
#include "turbo/volume_io.h"
#include "turbo/volume_mesh.h"

#include <chrono>
#include <cstdio>
#include <optional>
#include <sys/resource.h>
#include <unistd.h>

namespace {

namespace po = boost::program_options;

const char* kUsage =
    "usage: turbo COMMAND [options]\n\n"
    "commands:\n"
    "  mesh BLADE -o OUT.om   the whole method: source, mapping with layer advancing, smoothing,\n"
    "                         edge swapping (turbo mesh --help for its options)\n";

// Progress on stderr: one line per stage, and a bar while a stage runs if stderr is a terminal.
class Progress {
public:
    explicit Progress(bool quiet) : quiet_(quiet), tty_(::isatty(STDERR_FILENO) != 0) {}
    void start(const char* stage) {
        stage_ = stage;
        t0_ = std::chrono::steady_clock::now();
    }
    void bar(int done, int total, const char* what) {
        if (quiet_ || !tty_ || total <= 0) return;
        const int width = 30, fill = done * width / total;
        std::fprintf(stderr, "\rturbo mesh: %-10s [%.*s%*s] %d/%d %s", stage_, fill,
                     "##############################", width - fill, "", done, total, what);
        std::fflush(stderr);
    }
    const char* stage() const { return stage_; }
    // Clears a bar left on the terminal (before an error line).
    void clear() const {
        if (!quiet_ && tty_) std::fprintf(stderr, "\r\033[K");
    }
    double done(const std::string& summary) {
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
        if (!quiet_) {
            if (tty_) std::fprintf(stderr, "\r\033[K");
            std::fprintf(stderr, "turbo mesh: %-10s %s (%.3f s)\n", stage_, summary.c_str(), s);
        }
        return s;
    }

private:
    bool quiet_, tty_;
    const char* stage_ = "";
    std::chrono::steady_clock::time_point t0_;
};

std::string fmt(const char* f, double a, double b = 0.0, double c = 0.0) {
    char buf[160];
    std::snprintf(buf, sizeof buf, f, a, b, c);
    return buf;
}

// One row of the paper's Tables 1-2 (Kim & Cizmas 2002): its figures and ours over all layers.
struct Row {
    const char* name;
    double paper_tau;
    const char* paper_angles;
    bool have = false;
    double tau = 0.0, min_angle = 0.0, max_angle = 0.0;
    int inverted = 0;
};

void fill(Row& r, const turbo::OverallQuality& q) {
    r.have = true;
    r.tau = q.min_tau;
    r.min_angle = q.min_angle;
    r.max_angle = q.max_angle;
    r.inverted = q.inverted;
}

void measure(Row& r, const turbo::LayerStack& st, int threads) { fill(r, turbo::overall_quality(st, threads)); }

// The one-screen summary of the result.
void summary(const turbo::LayerStack& st, const std::vector<std::pair<const char*, double>>& times,
             const std::vector<Row>& rows, int threads) {
    const auto q = turbo::stack_quality(st, threads);
    double min_tau = 1.0, min_angle = 180.0, max_angle = 0.0, jac = 1.0, per = 0.0;
    int inverted = 0, worst = 0, bad_quads = 0;
    for (const auto& l : q) {
        if (l.min_tau < min_tau) {
            min_tau = l.min_tau;
            worst = l.layer;
        }
        inverted += l.inverted;
        min_angle = std::min(min_angle, l.min_angle);
        max_angle = std::max(max_angle, l.max_angle);
        jac = std::min(jac, l.ogrid.min_jacobian_ratio);
        bad_quads += l.ogrid.invalid_quads;
        per = std::max(per, l.periodic_error);
    }
    const int L = st.layer_count(), ni = st.ni(), nj = st.nj();
    const long tri_nodes = static_cast<long>(st.mesh().n_vertices());
    const long nodes = static_cast<long>(L) * (tri_nodes + static_cast<long>(ni) * (nj - 1));
    std::fprintf(stderr, "\nturbo mesh: %d layers x (%ld triangle-region nodes + O-grid %dx%d) = %ld nodes\n", L,
                 tri_nodes, ni, nj, nodes);
    std::fprintf(stderr, "  triangles per layer %zu, O-grid quads per layer %d\n", st.mesh().n_faces(), ni * (nj - 1));
    std::fprintf(stderr, "  min tau %.4f (layer %d), %d inverted triangles, angles %.2f .. %.2f deg\n", min_tau, worst,
                 inverted, min_angle, max_angle);
    std::fprintf(stderr, "  O-grid: min Jacobian ratio %.4f, %d invalid quads; periodic pair error %.3g\n", jac,
                 bad_quads, per);
    std::fprintf(stderr, "  min tau by span:");
    for (int k = 0; k < L; k += std::max(1, (L - 1) / 10))
        std::fprintf(stderr, " %.0f%%:%.3f", 100.0 * q[static_cast<std::size_t>(k)].span, q[static_cast<std::size_t>(k)].min_tau);
    std::fprintf(stderr, "\n  time:");
    double total = 0.0;
    for (const auto& [stage, s] : times) {
        std::fprintf(stderr, " %s %.3f s,", stage, s);
        total += s;
    }
    std::fprintf(stderr, " total %.3f s\n", total);
    std::fprintf(stderr, "\n  the paper's Tables 1-2 (Kim & Cizmas 2002) and ours, over all layers:\n");
    std::fprintf(stderr, "  %-34s %9s %15s | %9s %17s %8s\n", "case", "paper tau", "paper angles", "ours tau",
                 "ours angles (deg)", "inverted");
    for (const Row& r : rows) {
        if (!r.have) continue;
        char ours[40];
        std::snprintf(ours, sizeof ours, "%.2f .. %.2f", r.min_angle, r.max_angle);
        std::fprintf(stderr, "  %-34s %9.4f %15s | %9.4f %17s %8d\n", r.name, r.paper_tau, r.paper_angles, r.tau, ours,
                     r.inverted);
    }
}

// turbo mesh --timings: every stage's wall time and share, node insertion's parts, peak memory.
void print_timings(const std::vector<std::pair<const char*, double>>& times, const turbo::ImproveReport& ir,
                   const turbo::RefineReport* rr) {
    double total = 0.0;
    for (const auto& [stage, s] : times) total += s;
    rusage ru{};
    ::getrusage(RUSAGE_SELF, &ru);
    std::fprintf(stderr, "\nturbo mesh: timings (wall seconds, share of %.3f s; peak memory %.1f MB)\n", total,
                 static_cast<double>(ru.ru_maxrss) / 1024.0);
    auto line = [&](const char* what, double s) {
        std::fprintf(stderr, "  %-34s %10.3f s %6.1f %%\n", what, s, total > 0.0 ? 100.0 * s / total : 0.0);
    };
    for (const auto& [stage, s] : times) {
        line(stage, s);
        if (std::string(stage) == "swap") {
            line("  smoothing (node by node)", ir.seconds_smoothing);
            line("  swapping", ir.seconds_swapping);
            if (!ir.relaxation.empty()) line("  relaxation", ir.seconds_relaxation);
            line("  angle polish", ir.seconds_polish);
        }
        if (rr != nullptr && std::string(stage) == "refine") {
            line("  scoring the tubes", rr->seconds_scoring);
            const std::string c = "  " + std::to_string(rr->candidates) + " candidates tried";
            line(c.c_str(), rr->seconds_candidates);
            line("  smoothing + swapping the changes", rr->seconds_batches);
            if (!rr->relaxation.empty()) line("    of which relaxation", rr->seconds_relaxation);
            line("  angle polish", rr->seconds_polish);
        }
    }
}

int mesh(int argc, char** argv) {
    turbo::cli::Common common;
    turbo::cli::SourceFlags source_flags;
    turbo::cli::SmoothFlags smooth_flags;
    turbo::SourceOptions so;
    turbo::AdvanceOptions ao;
    turbo::ImproveOptions io;
    turbo::cli::RefineFlags refine_flags;
    turbo::RefineOptions ro;  // the paper's 400 inserted vertices by default
    std::string input, output, method = "patched";
    turbo::ExtrudeOptions extrude_options;
    bool msh22 = false, timings = false;
    turbo::cli::AdvanceFlags advance_flags;
    po::options_description opts("turbo mesh options");
    opts.add_options()
        ("input,i", po::value(&input), "blade file (.blade or BladeGen .inf); also the first argument")
        ("output,o", po::value(&output),
         "output file; its extension decides the format: .om (the stack), or the volume mesh as "
         ".vtu, .msh, .cgns or .su2 (see turbo-extrude)")
        ("tets", po::bool_switch(&extrude_options.tets), "volume mesh: split every cell into tetrahedra")
        ("msh2", po::bool_switch(&msh22), "volume mesh: .msh as Gmsh 2.2 (for OpenFOAM's gmshToFoam)")
        ("timings", po::bool_switch(&timings), "print where the time went, stage by stage (also with -q), and the peak memory");
    po::options_description stages("mapping, advancing and node insertion options (see turbo-map, turbo-advance, turbo-refine)");
    stages.add_options()
        ("method", po::value(&method)->default_value(method), "mapping method: background, patched or harmonic")
        ("steps", po::value(&ao.map_steps)->default_value(ao.map_steps), "harmonic mapping: sub-steps per layer");
    turbo::cli::add_advance_options(stages, ao, advance_flags);
    opts.add(turbo::cli::source_options(so, source_flags, "source options (see turbo-source)"))
        .add(stages)
        .add(turbo::cli::refine_options(ro, refine_flags, "vertices to insert in the worst tubes (0: none)"))
        .add(turbo::cli::improve_options(io, smooth_flags, "smooth + swap rounds at most (per control layer; after node insertion)"))
        .add(turbo::cli::polish_options(io, smooth_flags))
        .add(turbo::cli::relax_options(io, smooth_flags))
        .add(turbo::cli::common_options(common));
    po::positional_options_description pos;
    pos.add("input", 1);
    if (!turbo::cli::parse("turbo mesh", "BLADE -o OUT.om [options]", argc, argv, opts, common, pos)) return 0;
    if (input.empty()) throw turbo::cli::UsageError("no blade file given");
    if (output.empty()) throw turbo::cli::UsageError("no output given: -o OUT.om");
    const std::string ext = std::filesystem::path(output).extension().string();
    const bool volume = ext != ".om";
    if (volume) {
        try {
            turbo::volume_format(output);
        } catch (const turbo::InvalidInputError&) {
            throw turbo::cli::UsageError("-o " + output + ": unknown output format '" + ext +
                                         "' (give .om for the stack, or .vtu, .msh, .cgns, .su2 for the volume mesh)");
        }
    }
    if ((extrude_options.tets || msh22) && !volume) throw turbo::cli::UsageError("--tets and --msh2 go with a volume mesh output");
    if (msh22 && turbo::volume_format(output) != turbo::VolumeFormat::msh) throw turbo::cli::UsageError("--msh2 goes with -o MESH.msh");
    turbo::cli::check_output_folder(output);
    turbo::cli::finish_advance_options(ao, advance_flags);
    turbo::cli::finish_refine_options(ro, refine_flags);
    turbo::cli::finish_source_options(so, source_flags);
    turbo::cli::finish_improve_options(io, smooth_flags, common);
    ao.method = turbo::map_method(method);
    // turbo-advance takes its own copy of the swap and smoothing options: the same as turbo mesh's.
    ao.improve = io;

    turbo::cli::check_output_folder(output);
    Progress progress(common.quiet);
    // A failure of the method (exit 2) names the stage it happened in, then the layer and the
    // cell as the stage said them.
    try {
        std::vector<std::pair<const char*, double>> times;
        progress.start("source");
        const turbo::BladeSurface blade(turbo::read_blade(input));
        turbo::SourceReport sr;
        so.threads = common.threads;
        turbo::LayerStack stack = turbo::build_source(blade, so, &sr);
        times.emplace_back("source", progress.done(std::to_string(sr.source_nodes) + " nodes, " + std::to_string(sr.triangles) +
                                                   " triangles on layer " + std::to_string(sr.source_layer) +
                                                   fmt(", min tau %.4f", sr.min_tau)));
        if (!common.quiet) turbo::cli::source_notes("turbo mesh", sr);
        std::vector<Row> rows{{"mapping only (all from the source)", -0.6994, "-"},
                              {"MS (all from the source)", -0.0643, "n/a .. 179.8"},
                              {"MS + ES", 0.2137, "3.5 .. 150.0"},
                              {"MS + ES + NI", 0.2512, "11.9 .. 147.3"}};
        if (!common.quiet && ao.step > 0.0) {
            // The first two rows of the summary, on a copy: every layer mapped from the source at
            // once, then smoothed (the stages the advancing procedure interleaves).
            progress.start("tables");
            turbo::LayerStack copy = stack;
            turbo::MapOptions mo;
            mo.method = ao.method;
            mo.steps = ao.map_steps;
            mo.threads = io.smooth.threads;
            turbo::map_layers(copy, mo);
            measure(rows[0], copy, common.threads);
            turbo::smooth_layers(copy, io.smooth);
            measure(rows[1], copy, common.threads);
            times.emplace_back("tables", progress.done(fmt("mapping only %.4f, MS %.4f (for the summary)", rows[0].tau, rows[1].tau)));
        }
        progress.start("advance");
        ao.on_step = [&](int done, int total) { progress.bar(done, total, "control layers"); };
        const turbo::AdvanceReport ar = turbo::advance_layers(stack, ao);
        times.emplace_back("advance", progress.done(std::to_string(ar.control_layers.size()) + " control layers, " +
                                                    std::to_string(ar.swaps) + " swaps, " + turbo::map_method_name(ao.method) +
                                                    " mapping" + fmt(", min tau %.4f", ar.min_tau)));
        if (ar.mapped_set) {  // step 0: the advancing is the first two rows' mapping, then smoothing
            fill(rows[0], ar.mapped);
            fill(rows[1], ar.smoothed);
        }
        turbo::cli::advance_notes("turbo mesh", ar, ao);
        progress.start("swap");
        int round = 0;
        // The relaxation runs once, in the last smoothing and swapping: node insertion's if it
        // follows (its trials judge the node-by-node state, and the relaxation then moves the
        // inserted nodes too), else this one.
        const bool inserting = ro.add > 0 || ro.until_size;
        turbo::ImproveOptions swap_io = io;
        swap_io.relax = io.relax && !inserting;
        swap_io.on_round = [&](const turbo::ImproveRound&) { progress.bar(++round, io.max_rounds, "rounds"); };
        const turbo::ImproveReport ir = turbo::smooth_and_swap(stack, swap_io);
        int swaps = 0;
        for (const auto& r : ir.rounds) swaps += r.swaps;
        times.emplace_back("swap", progress.done(std::to_string(ir.rounds.size()) + " rounds of smoothing and swapping, " +
                                                 std::to_string(swaps) + " swaps" + turbo::cli::relaxed_note(ir.relaxation) +
                                                 fmt(", min tau %.4f", ir.min_tau_after)));
        measure(rows[2], stack, common.threads);
        double final_tau = ir.min_tau_after;
        int final_inverted = ir.inverted_after;
        bool settled = ir.converged;
        std::optional<turbo::RefineReport> refined;
        if (inserting) {
            progress.start("refine");
            ro.improve = io;
            ro.improve.on_round = nullptr;
            ro.on_step = [&](int done, int total) { progress.bar(done, total, "vertices"); };
            const turbo::RefineReport rr = turbo::refine(stack, ro);
            int rejected = 0;
            for (const auto& s : rr.steps) rejected += s.rejected;
            times.emplace_back("refine", progress.done(std::to_string(rr.inserted) + " vertices inserted, " +
                                                       std::to_string(rr.removed) + " removed in " +
                                                       std::to_string(rr.steps.size()) + " batches (" +
                                                       std::to_string(rejected) + " candidates undone)" +
                                                       turbo::cli::relaxed_note(rr.relaxation) + fmt(", min tau %.4f", rr.min_tau_after)));
            if (ro.until_size && rr.oversize_after > 0)
                std::cerr << "turbo mesh: note: " << rr.oversize_after
                          << " triangle tubes remain larger than the length scale: no insertion in them kept the quality\n";
            else if (!ro.until_size && rr.inserted - rr.removed < ro.add)
                std::cerr << "turbo mesh: note: " << rr.inserted - rr.removed << " of " << ro.add
                          << " vertices added: no further candidate kept the quality around it\n";
            measure(rows[3], stack, common.threads);
            refined = rr;
            final_tau = rr.min_tau_after;
            final_inverted = rr.inverted_after;
            if (rr.inserted + rr.removed > 0) settled = rr.converged;  // else the swapping's state stands
        }
        if (volume) {
            progress.start("extrude");
            extrude_options.threads = common.threads;
            const turbo::VolumeMesh mesh = turbo::extrude(stack, extrude_options);
            turbo::certify_volume(mesh, common.threads);  // exit 2 naming the cell
            times.emplace_back("extrude", progress.done(std::to_string(mesh.cell_count()) + " cells, valid"));
            progress.start("write");
            turbo::write_volume_file(output, mesh, msh22);
            times.emplace_back("write", progress.done(output));
        } else {
            progress.start("write");
            turbo::cli::write_output(output, [&](std::ostream& out) { turbo::write_stack(out, stack); });
            times.emplace_back("write", progress.done(output));
        }
        if (final_inverted > 0)
            std::cerr << "turbo mesh: note: " << final_inverted << " inverted triangles remain; min tau " << final_tau << "\n";
        if (!settled)
            std::cerr << "turbo mesh: note: smoothing and swapping did not settle within --max-rounds " << io.max_rounds
                      << " and --max-passes " << io.swap.max_passes << "\n";
        if (!common.quiet) summary(stack, times, rows, common.threads);
        if (timings) print_timings(times, ir, refined ? &*refined : nullptr);
    } catch (const turbo::MeshingError& e) {
        progress.clear();
        throw turbo::MeshingError(std::string(progress.stage()) + " stage: " + e.what());
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return turbo::cli::run("turbo", [&] {
        const std::string command = argc > 1 ? argv[1] : "";
        if (command == "mesh") return mesh(argc - 1, argv + 1);
        if (command == "--help" || command == "-h" || command == "help") {
            std::cout << kUsage;
            return 0;
        }
        if (command == "--version") {
            std::cout << "turbo (libturbo) " << TURBO_VERSION << "\n";
            return 0;
        }
        throw turbo::cli::UsageError(command.empty() ? "no command given (turbo mesh BLADE -o OUT.om)"
                                                     : "unknown command '" + command + "' (commands: mesh)");
    });
}
