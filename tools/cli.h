#pragma once
// Shared plumbing of the turbo-* tools: the common options, output to a file or stdout, and
// the one place where library exceptions become messages and exit codes.

#include "turbo/atomic_file.h"
#include "turbo/advance.h"
#include "turbo/error.h"
#include "turbo/relax.h"
#include "turbo/source.h"
#include "turbo/stack_io.h"
#include "turbo/version.h"

#include "../libturbo/src/huge_pages.h"  // the library's huge-page hint, also for the heap here

#include <boost/program_options.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <functional>
#include <iostream>
#include <new>
#include <string>
#include <thread>

#ifdef __linux__
#include <sched.h>
#endif
#ifdef __GLIBC__
#include <malloc.h>
#include <unistd.h>
#endif

namespace turbo::cli {

namespace po = boost::program_options;

/// Exit codes: 0 done, 1 bad input or usage, 2 the method could not produce a valid result.
enum Exit { ok = 0, bad_input = 1, failed = 2 };

/// Thrown for option errors the tools detect themselves.
struct UsageError : InvalidInputError {
    using InvalidInputError::InvalidInputError;
};

/// The CPUs a cgroup CPU quota allows this process (rounded up; cgroup v2's cpu.max or v1's
/// cfs quota and period, on the process's own group and its parents), 0 if none limits it or it
/// cannot be read. Containers (docker --cpus, Kubernetes limits) are limited so, not by affinity.
inline int cgroup_cpus() {
    double limit = 0.0;
    try {
        auto consider = [&](double quota, double period) {
            if (quota > 0.0 && period > 0.0 && (limit == 0.0 || quota / period < limit)) limit = quota / period;
        };
        std::ifstream groups("/proc/self/cgroup");
        std::string line;
        while (std::getline(groups, line)) {  // id:controllers:path
            const auto a = line.find(':'), b = a == std::string::npos ? a : line.find(':', a + 1);
            if (b == std::string::npos) continue;
            const std::string controllers = line.substr(a + 1, b - a - 1);
            const bool v2 = line.compare(0, a, "0") == 0 && controllers.empty();
            const bool v1 = ("," + controllers + ",").find(",cpu,") != std::string::npos;
            if (!v2 && !v1) continue;
            for (std::string path = line.substr(b + 1);;) {
                if (v2) {
                    std::ifstream f("/sys/fs/cgroup" + path + "/cpu.max");
                    std::string quota;
                    double period = 0.0;
                    if (f >> quota >> period && quota != "max") consider(std::stod(quota), period);
                } else {
                    std::ifstream q("/sys/fs/cgroup/cpu" + path + "/cpu.cfs_quota_us"), p("/sys/fs/cgroup/cpu" + path + "/cpu.cfs_period_us");
                    double quota = 0.0, period = 0.0;
                    if (q >> quota && p >> period) consider(quota, period);  // quota -1: none
                }
                if (path.empty() || path == "/") break;
                path.erase(path.find_last_of('/'));
            }
        }
    } catch (...) {  // unreadable or malformed: no limit known
        return 0;
    }
    return limit > 0.0 ? std::max(1, static_cast<int>(std::ceil(limit - 1e-9))) : 0;
}

/// --threads' default: the cores this process may run on (its CPU affinity, so taskset and
/// cgroup cpusets count, and no more than a cgroup CPU quota allows), at most 8: every loop
/// starts its own threads, and the stages gain little beyond that at the sizes we mesh. The
/// output does not depend on it.
inline int default_threads() {
    int n = 0;
#ifdef __linux__
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) == 0) n = CPU_COUNT(&set);
#endif
    if (n <= 0) n = static_cast<int>(std::thread::hardware_concurrency());
    if (const int quota = cgroup_cpus(); quota > 0) n = std::min(n, quota);
    return std::clamp(n, 1, 8);
}

struct Common {
    bool quiet = false;
    bool verbose = false;
    int threads = 1;
    bool help = false;
    bool version = false;
};

inline po::options_description common_options(Common& c) {
    po::options_description o("Common options");
    o.add_options()
        ("help,h", po::bool_switch(&c.help), "print this help and exit")
        ("version", po::bool_switch(&c.version), "print the version and exit")
        ("quiet,q", po::bool_switch(&c.quiet), "print nothing but errors")
        ("verbose,v", po::bool_switch(&c.verbose), "log progress to stderr")
        ("threads", po::value<int>(&c.threads)->default_value(default_threads(), "the cores available, at most 8"),
         "worker threads (>= 1; the output is the same for any count)");
    return o;
}

/// Parses \p argv against \p options (and positional \p pos); returns false when --help or
/// --version was handled.
inline bool parse(const char* tool, const char* usage, int argc, char** argv,
                  const po::options_description& options, Common& common,
                  const po::positional_options_description& pos = {}) {
    po::variables_map vm;
    po::store(po::command_line_parser(argc, argv).options(options).positional(pos).run(), vm);
    po::notify(vm);
    if (common.help) {
        std::cout << "usage: " << tool << " " << usage << "\n\n" << options << "\n";
        return false;
    }
    if (common.version) {
        std::cout << tool << " (libturbo) " << TURBO_VERSION << "\n";
        return false;
    }
    if (common.threads < 1) throw UsageError("--threads must be at least 1");
    return true;
}

/// Writes through \p write to \p path, or to stdout for "" or "-".
inline void write_output(const std::string& path, const std::function<void(std::ostream&)>& write) {
    if (path.empty() || path == "-") {
        write(std::cout);
        std::cout.flush();
        if (!std::cout) throw IOError("<stdout>: write error");
        return;
    }
    write_file_atomically(path, write);
}

/// The tools' allocator policy (glibc): blocks below 32 MB come from the heap, and freed memory
/// stays there up to 1 GB instead of going back to the system. By default glibc gives large
/// freed blocks back, and the next layer's arrays of the same size are faulted in again page by
/// page; a page fault is dear on a virtual machine like this one. Measured on rotor88 at 10
/// million nodes: 57.8 .. 62.6 s against 65.5 .. 68.5 s (the relaxation 30.1 .. 33.1 s against
/// 35.6 .. 36.1). The library leaves the allocator alone: a program that links it keeps its
/// own policy.
///
/// The heap's first 64 MB are also asked for transparent huge pages (where the kernel has them:
/// `/sys/kernel/mm/transparent_hugepage/enabled` madvise or always), as
/// `GLIBC_TUNABLES=glibc.malloc.hugetlb=1` would do for the whole heap: the heap is grown by 64 MB
/// once, here, and the whole 2 MB pages of that growth get `madvise(MADV_HUGEPAGE)`. Mapping a
/// 4 KB page costs about 9 us on this machine (40 MB touched page by page: 93 ms; as huge
/// pages: 2.4 ms). Measured on rotor88 at the paper's resolution to `.cgns`, alternating: 1,600
/// .. 1,800 page faults against 5,880, 0.664 .. 0.672 s against 0.697 s (`.om`: 0.633 against
/// 0.643 s). Nothing is resident before it is written; a hint, no value depends on it. Left out
/// where the environment sets glibc's own top pad (`GLIBC_TUNABLES=...malloc.top_pad...`),
/// which this would override.
inline void tune_allocator() {
#ifdef __GLIBC__
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
#ifdef MADV_HUGEPAGE
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    if (tunables && std::strstr(tunables, "malloc.top_pad")) return;
    constexpr std::uintptr_t pad = 64u << 20;
    mallopt(M_TOP_PAD, static_cast<int>(pad));
    const auto top0 = reinterpret_cast<std::uintptr_t>(sbrk(0));
    void* grow = std::malloc(1 << 20);  // the heap grows by it and the pad
    const auto top1 = reinterpret_cast<std::uintptr_t>(sbrk(0));
    const auto at = reinterpret_cast<std::uintptr_t>(grow);
    // Only if the heap grew and the block lies at its top (else glibc mapped it elsewhere):
    // from the block to the break is heap.
    if (grow && top1 >= top0 + pad && at < top1 && at + pad / 2 >= top0) detail::advise_huge_pages(grow, top1 - at);
    std::free(grow);  // back to the heap's top, which stays (the trim threshold)
    mallopt(M_TOP_PAD, 128 << 10);  // glibc's default again
#endif
#endif
}

/// Runs a tool's body, mapping every exception to one line on stderr and an exit code.
inline int run(const char* tool, const std::function<int()>& body) {
    tune_allocator();
    try {
        return body();
    } catch (const po::error& e) {
        std::cerr << tool << ": " << e.what() << " (see " << tool << " --help)\n";
        return bad_input;
    } catch (const UsageError& e) {
        std::cerr << tool << ": " << e.what() << " (see " << tool << " --help)\n";
        return bad_input;
    } catch (const InvalidInputError& e) {
        std::cerr << tool << ": " << e.what() << "\n";
        return bad_input;
    } catch (const IOError& e) {
        std::cerr << tool << ": " << e.what() << "\n";
        return bad_input;
    } catch (const MeshingError& e) {
        std::cerr << tool << ": " << e.what() << "\n";
        return failed;
    } catch (const std::bad_alloc&) {
        std::cerr << tool << ": out of memory\n";
        return bad_input;
    } catch (const std::exception& e) {
        std::cerr << tool << ": internal error: " << e.what() << "\n";
        return failed;
    }
}

}  // namespace turbo::cli

#include <unistd.h>

namespace turbo::cli {

/// The options of the source stage (turbo-source, turbo mesh) kept as text until checked.
struct SourceFlags {
    std::string ogrid = "120x10", first_cell = "0.002", inlet, outlet;
};

template <class Options>
po::options_description source_options(Options& o, SourceFlags& f, const char* title) {
    po::options_description d(title);
    d.add_options()
        ("layers", po::value(&o.layers)->default_value(o.layers), "number of layers, hub and shroud included")
        ("cluster", po::value(&o.cluster)->default_value(o.cluster),
         "first layer spacing at both endwalls as a span fraction (0: uniform)")
        ("ogrid", po::value(&f.ogrid)->default_value(f.ogrid), "O-grid nodes NIxNJ: around the blade x off the wall")
        ("first-cell", po::value(&f.first_cell)->default_value(f.first_cell),
         "first O-grid cell height: a fraction of the chord, or a length with a unit (e.g. 0.1mm)")
        ("growth", po::value(&o.ogrid.growth)->default_value(o.ogrid.growth), "O-grid cell height ratio")
        ("source-nodes", po::value(&o.source_nodes)->default_value(o.source_nodes),
         "target node count of the source mesh, O-grid ring excluded")
        ("source-span", po::value(&o.source_span)->default_value(o.source_span),
         "span fraction of the source layer (the nearest layer is used)")
        ("inlet", po::value(&f.inlet), "axial position of the inlet (metres, or with a unit); "
         "default half the largest axial chord upstream of the blade")
        ("outlet", po::value(&f.outlet), "axial position of the outlet; default likewise downstream")
        ("periodic-angle-limit", po::value(&o.periodic_angle_limit)->default_value(o.periodic_angle_limit),
         "largest angle (deg) from the axial direction of the periodic ribs' straight parts")
        ("rib-smoothing", po::value(&o.rib_smoothing)->default_value(o.rib_smoothing),
         "width of the Gaussian smoothing the periodic ribs, times the blade's meridional extent "
         "(0: the camber line and straight parts as they are)")
        ("grading", po::value(&o.grading)->default_value(o.grading),
         "growth rate of the source triangles' size away from the O-grid")
        ("min-angle", po::value(&o.min_angle)->default_value(o.min_angle),
         "refinement bound on the source triangles' smallest angle (deg)");
    return d;
}

inline std::pair<double, bool> parse_length(const std::string& text, const char* option);

/// Parses the text options of the source stage into \p o.
template <class Options>
void finish_source_options(Options& o, const SourceFlags& f) {
    int ni = 0, nj = 0;
    char x = 0, extra = 0;
    if (std::sscanf(f.ogrid.c_str(), "%d%c%d%c", &ni, &x, &nj, &extra) != 3 || x != 'x')
        throw UsageError("--ogrid: expected NIxNJ, e.g. 120x10, got '" + f.ogrid + "'");
    o.ogrid.ni = ni;
    o.ogrid.nj = nj;
    const auto fc = parse_length(f.first_cell, "--first-cell");
    o.ogrid.first_cell = fc.first;
    o.ogrid.first_cell_absolute = fc.second;
    if (!f.inlet.empty()) o.inlet = parse_length(f.inlet, "--inlet").first;
    if (!f.outlet.empty()) o.outlet = parse_length(f.outlet, "--outlet").first;
}

/// The smoothing options every tool that smooths takes (turbo-smooth, turbo-swap, turbo mesh).
struct SmoothFlags {
    bool no_periodic = false, no_slide = false;
    bool no_polish = false;  // the improve options' --no-polish
    bool no_relax = false;   // the improve options' --no-relax
    bool plain_relax = false;  // --relax-plain
};

/// The shortest text that reads back as \p v (for option defaults in --help).
inline std::string shortest(double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

template <class Options>
po::options_description smoothing_options(Options& o, SmoothFlags& f, const char* title) {
    po::options_description d(title);
    d.add_options()
        ("iterations", po::value(&o.iterations)->default_value(o.iterations), "sweeps per layer at most")
        ("tolerance", po::value(&o.tolerance)->default_value(o.tolerance, shortest(o.tolerance)),
         "stop when no node moves more than this fraction of its submesh's breadth in a sweep ...")
        ("tau-tolerance", po::value(&o.tau_tolerance)->default_value(o.tau_tolerance, shortest(o.tau_tolerance)),
         "... and the layer's min tau changed by at most this")
        ("trials", po::value(&o.trials)->default_value(o.trials), "step halvings per node and sweep")
        ("no-periodic", po::bool_switch(&f.no_periodic), "keep periodic nodes where they are")
        ("no-slide", po::bool_switch(&f.no_slide), "keep inlet and outlet nodes where they are");
    return d;
}

/// Checks the parsed smoothing options and applies the flags and the thread count.
template <class Options>
void finish_smoothing_options(Options& o, const SmoothFlags& f, const Common& c) {
    if (o.iterations < 0) throw UsageError("--iterations must not be negative");
    if (!(o.tolerance >= 0.0) || !(o.tau_tolerance >= 0.0))
        throw UsageError("--tolerance and --tau-tolerance must be non-negative numbers");
    if (o.trials < 1) throw UsageError("--trials must be at least 1");
    o.periodic = !f.no_periodic;
    o.slide = !f.no_slide;
    o.threads = c.threads;
}

/// The swapping and smoothing options of the tools that run the smoothing-swapping coupling
/// (turbo-swap, turbo-advance, turbo-refine, turbo mesh): --max-passes, --max-rounds and the
/// smoothing options. \p rounds says what a round limit applies to.
template <class Improve>
po::options_description improve_options(Improve& o, SmoothFlags& f, const char* rounds) {
    po::options_description d("swapping options (see turbo-swap)");
    d.add_options()
        ("max-passes", po::value(&o.swap.max_passes)->default_value(o.swap.max_passes),
         "swap passes over every edge at most")
        ("max-rounds", po::value(&o.max_rounds)->default_value(o.max_rounds), rounds);
    d.add(smoothing_options(o.smooth, f, "smoothing options (see turbo-smooth)"));
    return d;
}

/// The angle polishing options of the tools whose smoothing and swapping ends with it
/// (turbo-swap --with-smoothing, turbo-refine, turbo mesh): --polish-min-angle, --polish-max-angle, --no-polish.
template <class Improve>
po::options_description polish_options(Improve& o, SmoothFlags& f) {
    po::options_description d("angle polishing options (see turbo-swap)");
    d.add_options()
        ("polish-min-angle", po::value(&o.polish.min_angle)->default_value(o.polish.min_angle, shortest(o.polish.min_angle)),
         "after smoothing and swapping, polish the angles: triangles with a smaller angle (degrees) ...")
        ("polish-max-angle", po::value(&o.polish.max_angle)->default_value(o.polish.max_angle, shortest(o.polish.max_angle)),
         "... or a larger one get their interior corners moved toward the bounds, no layer's min tau lower")
        ("no-polish", po::bool_switch(&f.no_polish), "do not polish the angles");
    return d;
}

/// The relaxation options of the same tools (turbo-swap: with --with-smoothing only):
/// --no-relax, --relax-iterations, --relax-tolerance, --rounds-before-relax, --relax-drop, --relax-again,
/// --relax-power, --relax-plain.
template <class Improve>
po::options_description relax_options(Improve& o, SmoothFlags& f) {
    po::options_description d("relaxation options (see turbo-swap; turbo-swap: with --with-smoothing)");
    d.add_options()
        ("relax-iterations", po::value(&o.relaxation.iterations)->default_value(o.relaxation.iterations),
         "relax every layer: move all its nodes at once (L-BFGS, this many iterations per layer at most) to "
         "lower the sum of (min tau / tau)^p; after the smoothing and swapping rounds (turbo-swap "
         "--with-smoothing, turbo mesh --add 0), before node insertion's settling (turbo-refine, turbo mesh)")
        ("relax-tolerance", po::value(&o.relaxation.tolerance)->default_value(o.relaxation.tolerance, shortest(o.relaxation.tolerance)),
         "stop a layer's relaxation when the sum fell by less than this fraction over 10 iterations")
        ("rounds-before-relax", po::value(&o.rounds_before_relax)->default_value(o.rounds_before_relax),
         "when the relaxation follows the smoothing and swapping rounds: this many rounds at most before it "
         "(then one round of swapping alone on the relaxed points)")
        ("relax-drop", po::value(&o.relaxation.drop)->default_value(o.relaxation.drop, shortest(o.relaxation.drop)),
         "leave the preconditioner's factor entries below this magnitude out (0: the exact factor; "
         "smaller factor, faster iterations on large layers)")
        ("relax-again", po::value(&o.relaxation.again)->default_value(o.relaxation.again, shortest(o.relaxation.again)),
         "relax this part of each chain's layers once more: the worst in min tau among those that reached the "
         "iteration limit (0 .. 1; 0: none)")
        ("relax-power", po::value(&o.relaxation.power)->default_value(o.relaxation.power),
         "p of the relaxation (1 .. 64; larger: more weight on the worst triangles)")
        ("relax-plain", po::bool_switch(&f.plain_relax),
         "relax without the Laplacian preconditioner (plain L-BFGS: slower to move a large region at fine resolutions)")
        ("no-relax", po::bool_switch(&f.no_relax), "do not relax");
    return d;
}

/// The advancing options of turbo-advance and turbo mesh, added to \p d: --advance,
/// --fallback-advance, --no-repair, --no-warm-start; finish_advance_options checks them.
struct AdvanceFlags {
    bool no_repair = false, no_warm = false;
};

inline void add_advance_options(po::options_description& d, turbo::AdvanceOptions& o, AdvanceFlags& f) {
    d.add_options()
        ("advance", po::value(&o.step)->default_value(o.step, shortest(o.step)),
         "span fraction between control layers; 0: map every layer from the source at once and smooth")
        ("fallback-advance", po::value(&o.fallback_step)->default_value(o.fallback_step, shortest(o.fallback_step)),
         "with --advance 0: if that leaves an inverted triangle, a non-finite coordinate or periodic pairs off, "
         "advance this span fraction at a time instead (0: never)")
        ("no-repair", po::bool_switch(&f.no_repair),
         "before falling back, do not map the unusable layers again from their neighbours (outward from the source)")
        ("no-warm-start", po::bool_switch(&f.no_warm),
         "with --advance 0: smooth every layer from its mapped points (default: outward from the source, each layer "
         "starting from its neighbour's smoothing displacement)");
}

inline void finish_advance_options(turbo::AdvanceOptions& o, const AdvanceFlags& f) {
    if (!(o.step >= 0.0 && o.step <= 1.0)) throw UsageError("--advance must lie in [0, 1]");
    if (!(o.fallback_step >= 0.0 && o.fallback_step <= 1.0)) throw UsageError("--fallback-advance must lie in [0, 1]");
    o.repair = !f.no_repair;
    o.warm_start = !f.no_warm;
}

/// The source stage's notes on stderr (defaults moved, targets missed, little room to the ribs).
inline void source_notes(const char* tool, const turbo::SourceReport& r) {
    for (const std::string& n : r.notes) std::cerr << tool << ": note: " << n << "\n";
}

/// The notes on stderr when mapping every layer at once needed the repair or the fallback.
inline void advance_notes(const char* tool, const turbo::AdvanceReport& r, const turbo::AdvanceOptions& o) {
    if (!r.repaired.empty())
        std::cerr << tool << ": note: mapping every layer from the source left " << r.repaired.size()
                  << (r.repaired.size() == 1 ? " layer" : " layers") << " unusable (" << r.repaired_why
                  << "); mapped them again from their neighbours\n";
    if (!r.fell_back.empty())
        std::cerr << tool << ": note: mapping every layer from the source failed (" << r.fell_back << "); advanced "
                  << o.fallback_step << " of the span at a time instead\n";
}

/// ", K of N layers relaxed in I iterations in all (their min tau A -> B)" for a relaxation's
/// reports (the layers it ran on; I over them all, second passes included); empty if it did not
/// run.
inline std::string relaxed_note(const std::vector<turbo::RelaxReport>& reports) {
    int ran = 0, kept = 0;
    long iterations = 0;
    double before = 1.0, after = 1.0;
    for (const auto& r : reports) {
        if (!r.relaxed) continue;
        ++ran;
        kept += r.kept;
        iterations += r.iterations;
        before = std::min(before, r.min_tau_before);
        after = std::min(after, r.min_tau_after);
    }
    if (ran == 0) return "";
    char buf[160];
    std::snprintf(buf, sizeof buf, ", %d of %d layers relaxed in %ld iterations in all (min tau %.4f -> %.4f)", kept, ran, iterations, before,
                  after);
    return buf;
}

template <class Improve>
void finish_improve_options(Improve& o, const SmoothFlags& f, const Common& c) {
    if (o.relaxation.iterations < 0) throw UsageError("--relax-iterations must not be negative");
    if (o.relaxation.power < 1 || o.relaxation.power > 64) throw UsageError("--relax-power must lie in 1 .. 64");
    if (!(o.relaxation.tolerance >= 0.0)) throw UsageError("--relax-tolerance must be a non-negative number");
    if (!(o.relaxation.drop >= 0.0 && o.relaxation.drop < 1.0)) throw UsageError("--relax-drop must lie in [0, 1)");
    if (!(o.relaxation.again >= 0.0 && o.relaxation.again <= 1.0)) throw UsageError("--relax-again must lie in [0, 1]");
    if (o.rounds_before_relax < 1) throw UsageError("--rounds-before-relax must be at least 1");
    o.relax = !f.no_relax;
    o.relaxation.precondition = !f.plain_relax;
    if (o.swap.max_passes < 0) throw UsageError("--max-passes must not be negative");
    if (o.max_rounds < 1) throw UsageError("--max-rounds must be at least 1");
    if (!(o.polish.min_angle > 0.0 && o.polish.min_angle < 60.0))
        throw UsageError("--polish-min-angle must lie in (0, 60) degrees");
    if (!(o.polish.max_angle > 60.0 && o.polish.max_angle < 180.0))
        throw UsageError("--polish-max-angle must lie in (60, 180) degrees");
    o.angles = !f.no_polish;
    finish_smoothing_options(o.smooth, f, c);
}

/// The negated switches of the node insertion options.
struct RefineFlags {
    bool no_remove = false;
};

/// The node insertion options of turbo-refine and turbo mesh: --add, --step-fraction,
/// --until-size, --size-tolerance. \p add_help says what --add does in the tool.
template <class Refine>
po::options_description refine_options(Refine& o, RefineFlags& f, const char* add_help) {
    po::options_description d("node insertion options (see turbo-refine)");
    d.add_options()
        ("add", po::value(&o.add)->default_value(o.add), add_help)
        ("step-fraction", po::value(&o.step_fraction)->default_value(o.step_fraction, shortest(o.step_fraction)),
         "fraction of --add (with --until-size: of the tubes too large) inserted per batch before smoothing and swapping")
        ("until-size", po::bool_switch(&o.until_size),
         "insert until every triangle tube meets the length scale (the source mesh's size field on each layer's own "
         "O-grid ring), instead of --add vertices")
        ("size-tolerance", po::value(&o.size_tolerance)->default_value(o.size_tolerance, shortest(o.size_tolerance)),
         "a tube meets the length scale while its triangles' equilateral side is at most this many times it")
        ("size-drop", po::value(&o.size_drop)->default_value(o.size_drop, shortest(o.size_drop)),
         "a split for size is kept if the min tau around it falls by at most this (never below the stack's)")
        ("quality-band", po::value(&o.quality_band)->default_value(o.quality_band, shortest(o.quality_band)),
         "quality candidates: the worst tubes whose min tau is within this of the worst one's (those that bound the "
         "minimum; 2: any)")
        ("trial-sweeps", po::value(&o.trial_sweeps)->default_value(o.trial_sweeps),
         "smoothing sweeps per layer when a candidate change is tried (its ring): enough to decide whether it helps")
        ("settle-sweeps", po::value(&o.settle_sweeps)->default_value(o.settle_sweeps),
         "smoothing sweeps per layer in each round of smoothing and swapping after the last batch")
        ("no-remove", po::bool_switch(&f.no_remove),
         "never remove a vertex (by default, where neither split helps a worst tube, its shortest edge on its worst "
         "layer is collapsed if that helps)");
    return d;
}

template <class Refine>
void finish_refine_options(Refine& o, const RefineFlags& f) {
    o.remove = !f.no_remove;
    if (o.add < 0) throw UsageError("--add must not be negative");
    if (!(o.step_fraction > 0.0 && o.step_fraction <= 1.0)) throw UsageError("--step-fraction must lie in (0, 1]");
    if (!(o.size_tolerance >= 1.0 && o.size_tolerance <= 100.0)) throw UsageError("--size-tolerance must lie in [1, 100]");
    if (!(o.size_drop >= 0.0 && o.size_drop <= 1.0)) throw UsageError("--size-drop must lie in [0, 1]");
    if (!(o.quality_band >= 0.0 && o.quality_band <= 2.0)) throw UsageError("--quality-band must lie in [0, 2]");
    if (o.trial_sweeps < 1) throw UsageError("--trial-sweeps must be at least 1");
    if (o.settle_sweeps < 0) throw UsageError("--settle-sweeps must not be negative");
}

/// A whole input, read into memory: \p input names a file, or stdin for "" or "-".
struct Input {
    std::string name;   ///< the file name, or "<stdin>"
    std::string bytes;
    bool is_stack() const { return bytes.compare(0, 2, "OM") == 0; }
    bool is_off() const {
        const auto first = bytes.find_first_not_of(" \t\r\n");
        return first != std::string::npos && bytes.compare(first, 3, "OFF") == 0;
    }
};

inline Input read_input(const std::string& input) {
    Input in;
    in.name = input_name(input);
    in.bytes = read_file_bytes(input);
    return in;
}

/// Fails early, before any work, if the folder of output \p path does not exist.
inline void check_output_folder(const std::string& path) {
    if (path.empty() || path == "-") return;
    const std::filesystem::path out(path);
    const std::filesystem::path dir = out.has_parent_path() ? out.parent_path() : ".";
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec))
        throw IOError(path + ": the folder " + dir.string() + " does not exist");
}

/// Writes a picture through \p draw, which writes the file itself (Cairo): to a temporary name
/// beside \p path, renamed when complete, removed on failure.
inline void write_picture(const std::string& path, const std::function<void(const std::string&)>& draw) {
    check_output_folder(path);
    const std::filesystem::path out(path);
    const std::filesystem::path dir = out.has_parent_path() ? out.parent_path() : ".";
    std::error_code ec;
    const std::filesystem::path tmp =
        dir / ("." + out.stem().string() + ".tmp." + std::to_string(::getpid()) + out.extension().string());
    try {
        draw(tmp.string());
        std::filesystem::rename(tmp, out);
    } catch (...) {
        std::filesystem::remove(tmp, ec);
        throw;
    }
}

/// Refuses to write binary data to a terminal.
inline void check_binary_stdout(const std::string& path, const char* what) {
    if ((path.empty() || path == "-") && ::isatty(STDOUT_FILENO))
        throw UsageError(std::string("refusing to write ") + what +
                         " to a terminal: give -o FILE or pipe it into another tool");
}

/// Parses a length: a plain number (returned with absolute = false) or a number followed by a
/// unit m, cm, mm, in or ft (converted to metres, absolute = true).
inline std::pair<double, bool> parse_length(const std::string& text, const char* option) {
    std::size_t pos = 0;
    double v = 0.0;
    try {
        v = std::stod(text, &pos);
    } catch (const std::exception&) {
        throw UsageError(std::string(option) + ": '" + text + "' is not a length");
    }
    const std::string unit = text.substr(pos);
    if (!std::isfinite(v)) throw UsageError(std::string(option) + ": '" + text + "' is not finite");
    if (unit.empty()) return {v, false};
    static const std::pair<const char*, double> units[] = {
        {"m", 1.0}, {"cm", 0.01}, {"mm", 0.001}, {"in", 0.0254}, {"ft", 0.3048}};
    for (const auto& [name, f] : units)
        if (unit == name) return {v * f, true};
    throw UsageError(std::string(option) + ": unknown unit '" + unit + "' (m, cm, mm, in, ft)");
}

}  // namespace turbo::cli
