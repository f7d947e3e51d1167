// Benchmarks of edge swapping (turbo-swap) and of the whole driver (turbo mesh) on rotor88 at
// the paper's resolution (51 layers, O-grid 120 x 10, 480 source nodes on the hub).
// SwapEdges: swap_edges on the mapped (background) and smoothed stack; reports swaps per second.
// TurboMesh: source, advancing (10 %), smoothing and swapping, node insertion (400) as `turbo
// mesh` runs them by default, with 1 and 2 threads; wall time (UseRealTime) and the CPU time of
// all threads.
// Run: build/tests/bench/bench_swap
#include "turbo/advance.h"
#include "turbo/blade_io.h"
#include "turbo/improve.h"
#include "turbo/map.h"
#include "turbo/refine.h"
#include "turbo/smooth.h"
#include "turbo/source.h"
#include "turbo/swap.h"

#include <benchmark/benchmark.h>

#ifndef TURBO_MESHES_DIR
#error "TURBO_MESHES_DIR must name the meshes/ folder"
#endif

namespace {

const turbo::BladeSurface& rotor88() {
    static const turbo::BladeSurface blade(turbo::read_blade(std::string(TURBO_MESHES_DIR) + "/rotor88.blade"));
    return blade;
}

const turbo::LayerStack& smoothed_rotor88() {
    static const turbo::LayerStack st = [] {
        turbo::LayerStack s = turbo::build_source(rotor88(), turbo::SourceOptions{});
        turbo::map_layers(s, turbo::MapOptions{});
        turbo::SmoothOptions o;
        o.threads = 2;
        turbo::smooth_layers(s, o);
        return s;
    }();
    return st;
}

void SwapEdges(benchmark::State& state) {
    const turbo::LayerStack& base = smoothed_rotor88();
    double swaps = 0.0;
    for (auto _ : state) {
        state.PauseTiming();
        turbo::LayerStack st = base;
        state.ResumeTiming();
        swaps = turbo::swap_edges(st).swaps;
        benchmark::DoNotOptimize(st.mesh().n_faces());
    }
    state.counters["swaps"] = swaps;
    state.counters["swaps_per_s"] = benchmark::Counter(swaps, benchmark::Counter::kIsIterationInvariantRate);
}

void TurboMesh(benchmark::State& state) {
    turbo::AdvanceOptions ao;
    ao.improve.smooth.threads = static_cast<int>(state.range(0));
    for (auto _ : state) {
        turbo::LayerStack st = turbo::build_source(rotor88(), turbo::SourceOptions{});
        turbo::advance_layers(st, ao);
        turbo::smooth_and_swap(st, ao.improve);
        turbo::RefineOptions ro;
        ro.improve = ao.improve;
        const turbo::RefineReport r = turbo::refine(st, ro);
        state.counters["min_tau"] = r.min_tau_after;
        state.counters["inserted"] = r.inserted;
        benchmark::DoNotOptimize(st.mesh().n_faces());
    }
}

}  // namespace

BENCHMARK(SwapEdges)->Unit(benchmark::kMillisecond);
BENCHMARK(TurboMesh)->Arg(1)->Arg(2)->Iterations(1)->MeasureProcessCPUTime()->UseRealTime()->Unit(benchmark::kSecond);

BENCHMARK_MAIN();
