// Benchmarks of the relaxation (turbo/relax.h) on layers of the 10-million-node case's size:
// rotor88 with O-grid 400 x 24 (growth 1.1, first cell 0.0005) and 40,000 source nodes, mapped
// to three layers (the hub, mid-span, the tip) and smoothed.
// Preconditioner: one solve P^-1 d of the relaxation's L-BFGS (relax_plan.h), on one thread.
// RelaxLayer/N: the tip layer relaxed for a fixed N iterations (tolerance 0) from its smoothed
// points, on one thread: N = 0 is the set-up (the plan, the factorisation), so the difference
// between the two runs over 40 is the time per iteration.
// Run: build/tests/bench/bench_relax
#include "../../libturbo/src/relax_plan.h"

#include "turbo/blade_io.h"
#include "turbo/map.h"
#include "turbo/relax.h"
#include "turbo/smooth.h"
#include "turbo/source.h"

#include <benchmark/benchmark.h>

#include <random>

#ifndef TURBO_MESHES_DIR
#error "TURBO_MESHES_DIR must name the meshes/ folder"
#endif

namespace {

const turbo::LayerStack& large_layers() {
    static const turbo::LayerStack st = [] {
        const turbo::BladeSurface blade(turbo::read_blade(std::string(TURBO_MESHES_DIR) + "/rotor88.blade"));
        turbo::SourceOptions so;
        so.layers = 3;
        so.source_nodes = 40000;
        so.ogrid.ni = 400;
        so.ogrid.nj = 24;
        so.ogrid.growth = 1.1;
        so.ogrid.first_cell = 0.0005;
        turbo::LayerStack s = turbo::build_source(blade, so);
        turbo::map_layers(s, turbo::MapOptions{});
        turbo::SmoothOptions sm;
        sm.threads = 2;
        turbo::smooth_layers(s, sm);
        return s;
    }();
    return st;
}

void Preconditioner(benchmark::State& state) {
    const turbo::LayerStack& st = large_layers();
    const turbo::RelaxOptions o;
    const turbo::detail::Plan plan = turbo::detail::make_plan(st, o);
    const turbo::detail::Preconditioner pc(plan, st.mesh(), o.tuning.drop);
    std::mt19937 gen(1);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Eigen::VectorXd d0(plan.variables);
    for (int i = 0; i < plan.variables; ++i) d0[i] = u(gen);
    Eigen::VectorXd d = d0;
    std::vector<double> work;
    turbo::detail::Assist alone;
    for (auto _ : state) {
        d = d0;
        pc.apply(d, work, alone);
        benchmark::DoNotOptimize(d.data());
    }
    state.counters["variables"] = plan.variables;
}

void RelaxLayer(benchmark::State& state) {
    const turbo::LayerStack& base = large_layers();
    turbo::RelaxOptions o;
    o.iterations = static_cast<int>(state.range(0));
    o.tolerance = 0.0;
    o.tuning.again = 0.0;
    o.layers = {base.layer_count() - 1};
    int iterations = 0;
    double after = 0.0;
    for (auto _ : state) {
        state.PauseTiming();
        turbo::LayerStack st = base;
        state.ResumeTiming();
        const auto reps = turbo::relax_layers(st, o);
        iterations = reps.back().iterations;
        after = reps.back().min_tau_after;
        benchmark::DoNotOptimize(st.mesh().n_faces());
    }
    state.counters["iterations"] = iterations;
    state.counters["min_tau"] = after;
}

}  // namespace

BENCHMARK(Preconditioner)->Unit(benchmark::kMicrosecond);
BENCHMARK(RelaxLayer)->Arg(0)->Arg(40)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
