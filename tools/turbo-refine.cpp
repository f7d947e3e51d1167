// turbo-refine: node insertion in the worst triangle tubes, each change settled around it and
// kept only if it helps, then smoothing and swapping around the changes until they settle and
// the angle polish (the paper's MS + ES + NI).

#include "cli.h"

#include "turbo/refine.h"
#include "turbo/stack_io.h"

#include <chrono>
#include <cstdio>

int main(int argc, char** argv) {
    return turbo::cli::run("turbo-refine", [&] {
        namespace po = boost::program_options;
        turbo::cli::Common common;
        turbo::cli::SmoothFlags flags;
        std::string input, output;
        turbo::cli::RefineFlags refine_flags;
        turbo::RefineOptions o;
        po::options_description opts("turbo-refine options");
        // clang-format off
        opts.add_options()
            ("input,i", po::value(&input), "stack (.om; default stdin); also the first argument")
            ("output,o", po::value(&output), "stack (.om; default stdout)")
            ;
        // clang-format on
        opts.add(turbo::cli::refine_options(o, refine_flags, "vertices to insert"))
            .add(turbo::cli::improve_options(o.improve, flags, "smooth + swap rounds after the last batch at most"))
            .add(turbo::cli::polish_options(o.improve, flags))
            .add(turbo::cli::relax_options(o.improve, flags))
            .add(turbo::cli::common_options(common));
        po::positional_options_description pos;
        pos.add("input", 1);
        if (!turbo::cli::parse("turbo-refine",
                               "[stack.om] [-o OUT.om] [--add 400 | --until-size] [--step-fraction 0.25]", argc, argv,
                               opts, common, pos))
            return 0;
        turbo::cli::finish_refine_options(o, refine_flags);
        turbo::cli::finish_improve_options(o.improve, flags, common);
        turbo::cli::check_output_folder(output);
        turbo::cli::check_binary_stdout(output, "a stack");
        const auto t0 = std::chrono::steady_clock::now();
        turbo::LayerStack stack = turbo::read_stack_file(input);
        const turbo::RefineReport r = turbo::refine(stack, o);
        turbo::cli::write_output(output, [&](std::ostream& out) { turbo::write_stack(out, stack); });
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (r.inverted_after > 0)
            std::cerr << "turbo-refine: note: " << r.inverted_after << " inverted triangles remain; min tau "
                      << r.min_tau_after << "\n";
        if (!r.converged)
            std::cerr << "turbo-refine: note: smoothing and swapping after the last batch did not settle\n";
        if (common.verbose) {
            std::fprintf(stderr,
                         "turbo-refine: %d vertices inserted, %d removed in %zu batches, min tau %.4f -> %.4f; "
                         "tubes too large for the length scale %d -> %d (largest ratio %.2f); %.3f s\n",
                         r.inserted, r.removed, r.steps.size(), r.min_tau_before, r.min_tau_after, r.oversize_before,
                         r.oversize_after, r.max_size_ratio_after, seconds);
            for (std::size_t n = 0; n < r.steps.size(); ++n) {
                const auto& s = r.steps[n];
                std::fprintf(stderr,
                             "turbo-refine: batch %zu: %d vertices inserted (%d for size), %d removed, %d undone "
                             "(worst tube %.4f, %d too large), "
                             "%d swaps, min tau %.4f\n",
                             n + 1, s.inserted, s.by_size, s.removed, s.rejected, s.worst, s.oversize, s.swaps,
                             s.min_tau);
            }
            std::fprintf(stderr,
                         "turbo-refine: then %d rounds of smoothing and swapping around the changes, %d swaps%s; "
                         "angle polish: %d -> %d triangles out of the bounds\n",
                         r.settle_rounds, r.settle_swaps, turbo::relaxation_summary(r.relaxation).c_str(),
                         r.polish.outside_before, r.polish.outside_after);
        }
        return 0;
    });
}
