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
        turbo::cli::AdvanceFlags advance_flags;
        turbo::AdvanceOptions o;
        std::string input, output, method = turbo::map_method_name(o.method);
        po::options_description opts("turbo-advance options");
        // clang-format off
        opts.add_options()
            ("input,i", po::value(&input), "stack (.om; default stdin); also the first argument")
            ("output,o", po::value(&output), "stack (.om; default stdout)");
        // clang-format on
        turbo::cli::add_advance_options(opts, o, advance_flags);
        // clang-format off
        opts.add_options()
            ("method", po::value(&method)->default_value(method), "mapping method (see turbo-map)")
            ("steps", po::value(&o.tuning.map_steps)->default_value(o.tuning.map_steps), "harmonic mapping: sub-steps per layer");
        // clang-format on
        opts.add(turbo::cli::improve_options(o.improve, flags, "smooth + swap rounds per control layer at most"))
            .add(turbo::cli::common_options(common));
        po::positional_options_description pos;
        pos.add("input", 1);
        if (!turbo::cli::parse("turbo-advance", "[stack.om] [-o OUT.om] [--advance 0] [--method patched]", argc, argv,
                               opts, common, pos))
            return 0;
        turbo::cli::finish_advance_options(o, advance_flags);
        o.method = turbo::map_method(method);
        turbo::cli::finish_improve_options(o.improve, flags, common);
        turbo::cli::check_binary_stdout(output, "a stack");
        turbo::cli::check_output_folder(output);
        const auto t0 = std::chrono::steady_clock::now();
        turbo::LayerStack stack = turbo::read_stack_file(input);
        const turbo::AdvanceReport r = turbo::advance_layers(stack, o);
        turbo::cli::write_output(output, [&](std::ostream& out) { turbo::write_stack(out, stack); });
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        turbo::cli::advance_notes("turbo-advance", r, o);
        if (r.inverted > 0)
            std::cerr << "turbo-advance: note: " << r.inverted << " inverted triangles remain; min tau " << r.min_tau
                      << "\n";
        if (common.verbose) {
            std::fprintf(stderr, "turbo-advance: %zu control layers, %d swaps, min tau %.4f over every layer; %.3f s\n",
                         r.control_layers.size(), r.swaps, r.min_tau, seconds);
            for (const auto& s : r.steps)
                std::fprintf(stderr,
                             "turbo-advance: control layer %3d (from %3d): %2d rounds, %5d sweeps, %4d swaps, min tau "
                             "%.4f over the control layers\n",
                             s.layer, s.from, s.rounds, s.sweeps, s.swaps, s.min_tau);
        }
        return 0;
    });
}
