// turbo-advance: the paper's layer-advancing procedure. From a stack with its source layer set
// (turbo-source), control layers one step of span apart are mapped from their predecessor,
// smoothed and swapped together; then the other layers are mapped from their nearest control
// layer and smoothed.

#include "cli.h"

#include "turbo/advance.h"
#include "turbo/stack_io.h"

#include <chrono>
#include <cstdio>

int main(int argc, char** argv) {
    return turbo::cli::run("turbo-advance", [&] {
        namespace po = boost::program_options;
        turbo::cli::Common common;
        turbo::cli::SmoothFlags flags;
        std::string input, output, method = "patched";
        bool no_repair = false, no_warm = false;
        turbo::AdvanceOptions o;
        po::options_description opts("turbo-advance options");
        opts.add_options()
            ("input,i", po::value(&input), "stack (.om; default stdin); also the first argument")
            ("output,o", po::value(&output), "stack (.om; default stdout)")
            ("advance", po::value(&o.step)->default_value(o.step, turbo::cli::shortest(o.step)),
             "span fraction between control layers; 0: map every layer from the source at once and smooth")
            ("fallback-advance", po::value(&o.fallback_step)->default_value(o.fallback_step, turbo::cli::shortest(o.fallback_step)),
             "with --advance 0: if that leaves an inverted triangle, a non-finite coordinate or periodic pairs off, "
             "advance this span fraction at a time instead (0: never)")
            ("no-repair", po::bool_switch(&no_repair),
             "before falling back, do not map the unusable layers again from their neighbours (outward from the source)")
            ("no-warm-start", po::bool_switch(&no_warm),
             "with --advance 0: smooth every layer from its mapped points (default: outward from the source, each layer "
             "starting from its neighbour's smoothing displacement)")
            ("method", po::value(&method)->default_value(method), "mapping method (see turbo-map)")
            ("steps", po::value(&o.map_steps)->default_value(o.map_steps), "harmonic mapping: sub-steps per layer");
        opts.add(turbo::cli::improve_options(o.improve, flags, "smooth + swap rounds per control layer at most"))
            .add(turbo::cli::common_options(common));
        po::positional_options_description pos;
        pos.add("input", 1);
        if (!turbo::cli::parse("turbo-advance", "[stack.om] [-o OUT.om] [--advance 0] [--method patched]",
                               argc, argv, opts, common, pos))
            return 0;
        if (!(o.step >= 0.0 && o.step <= 1.0)) throw turbo::cli::UsageError("--advance must lie in [0, 1]");
        o.repair = !no_repair;
        o.warm_start = !no_warm;
        if (!(o.fallback_step >= 0.0 && o.fallback_step <= 1.0))
            throw turbo::cli::UsageError("--fallback-advance must lie in [0, 1]");
        o.method = turbo::map_method(method);
        turbo::cli::finish_improve_options(o.improve, flags, common);
        turbo::cli::check_binary_stdout(output, "a stack");
        turbo::cli::check_output_folder(output);
        const auto t0 = std::chrono::steady_clock::now();
        turbo::LayerStack stack = turbo::read_stack_file(input);
        const turbo::AdvanceReport r = turbo::advance_layers(stack, o);
        turbo::cli::write_output(output, [&](std::ostream& out) { turbo::write_stack(out, stack); });
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!r.repaired.empty())
            std::cerr << "turbo-advance: note: mapping every layer from the source left " << r.repaired.size()
                      << (r.repaired.size() == 1 ? " layer" : " layers") << " unusable (" << r.repaired_why
                      << "); mapped them again from their neighbours\n";
        if (!r.fell_back.empty())
            std::cerr << "turbo-advance: note: mapping every layer from the source failed (" << r.fell_back
                      << "); advanced " << o.fallback_step << " of the span at a time instead\n";
        if (r.inverted > 0)
            std::cerr << "turbo-advance: note: " << r.inverted << " inverted triangles remain; min tau " << r.min_tau << "\n";
        if (common.verbose) {
            std::fprintf(stderr, "turbo-advance: %zu control layers, %d swaps, min tau %.4f over every layer; %.3f s\n",
                         r.control_layers.size(), r.swaps, r.min_tau, seconds);
            for (const auto& s : r.steps)
                std::fprintf(stderr, "turbo-advance: control layer %3d (from %3d): %2d rounds, %5d sweeps, %4d swaps, min tau %.4f over the control layers\n",
                             s.layer, s.from, s.rounds, s.sweeps, s.swaps, s.min_tau);
        }
        return 0;
    });
}
