// turbo-swap: quad-tube edge swapping on a stack's shared topology, alone or alternated with
// smoothing until neither changes anything (the paper's coupling).

#include "cli.h"

#include "turbo/improve.h"
#include "turbo/stack_io.h"
#include "turbo/swap.h"

#include <chrono>
#include <cstdio>

int main(int argc, char** argv) {
    return turbo::cli::run("turbo-swap", [&] {
        namespace po = boost::program_options;
        turbo::cli::Common common;
        std::string input, output;
        bool with_smoothing = false;
        turbo::cli::SmoothFlags flags;
        turbo::ImproveOptions o;
        po::options_description opts("turbo-swap options");
        // clang-format off
        opts.add_options()
            ("input,i", po::value(&input), "stack (.om; default stdin); also the first argument")
            ("output,o", po::value(&output), "stack (.om; default stdout)")
            ("with-smoothing", po::bool_switch(&with_smoothing),
             "alternate smoothing and swapping until a round swaps nothing (with the relaxation: "
             "--rounds-before-relax rounds, the relaxation, then swapping alone)");
        // clang-format on
        opts.add(turbo::cli::improve_options(o, flags, "--with-smoothing: smooth + swap rounds at most"))
            .add(turbo::cli::polish_options(o, flags))
            .add(turbo::cli::relax_options(o, flags))
            .add(turbo::cli::common_options(common));
        po::positional_options_description pos;
        pos.add("input", 1);
        if (!turbo::cli::parse("turbo-swap", "[stack.om] [-o OUT.om] [--max-passes N] [--with-smoothing]", argc, argv,
                               opts, common, pos))
            return 0;
        turbo::cli::finish_improve_options(o, flags, common);
        turbo::cli::check_binary_stdout(output, "a stack");
        turbo::cli::check_output_folder(output);
        const auto t0 = std::chrono::steady_clock::now();
        turbo::LayerStack stack = turbo::read_stack_file(input);
        double before = 0.0, after = 0.0;
        int inverted = 0, swaps = 0;
        std::vector<int> per_pass;
        turbo::ImproveReport improve;
        if (with_smoothing) {
            improve = turbo::smooth_and_swap(stack, o);
            before = improve.min_tau_before;
            after = improve.min_tau_after;
            inverted = improve.inverted_after;
            for (const auto& r : improve.rounds) swaps += r.swaps;
        } else {
            const turbo::SwapReport r = turbo::swap_edges(stack, o.swap);
            before = r.min_tau_before;
            after = r.min_tau_after;
            inverted = r.inverted_after;
            swaps = r.swaps;
            per_pass = r.swaps_per_pass;
        }
        turbo::cli::write_output(output, [&](std::ostream& out) { turbo::write_stack(out, stack); });
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (inverted > 0)
            std::cerr << "turbo-swap: note: " << inverted << " inverted triangles remain; min tau " << after << "\n";
        if (with_smoothing && !improve.converged)
            std::cerr << "turbo-swap: note: smoothing and swapping did not settle within --max-rounds " << o.max_rounds
                      << " and --max-passes " << o.swap.max_passes << "\n";
        if (common.verbose) {
            std::fprintf(stderr, "turbo-swap: %d swaps, min tau %.4f -> %.4f over the set layers%s; %.3f s\n", swaps,
                         before, after, turbo::relaxation_summary(improve.relaxation).c_str(), seconds);
            for (std::size_t p = 0; p < per_pass.size(); ++p)
                std::fprintf(stderr, "turbo-swap: pass %zu: %d swaps\n", p + 1, per_pass[p]);
            for (std::size_t r = 0; r < improve.rounds.size(); ++r) {
                const auto& x = improve.rounds[r];
                std::fprintf(stderr, "turbo-swap: round %zu: smoothing %d sweeps, %d moves; %d swaps; min tau %.4f\n",
                             r + 1, x.sweeps, x.moves, x.swaps, x.min_tau);
            }
        }
        return 0;
    });
}
