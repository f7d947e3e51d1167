// Benchmarks of smoothing (turbo-smooth) on rotor88 at the paper's resolution (51 layers, 480
// source nodes, 120 ring nodes), mapped by the paper's background blocks. Reports node updates
// (one visit of a movable node or periodic pair, accepted or not) per second of CPU per thread,
// and the wall time, for 1 and 2 threads: the 2-thread speedup is the ratio of the wall times.
// Run: build/tests/bench/bench_smooth
#include "turbo/blade_io.h"
#include "turbo/map.h"
#include "turbo/smooth.h"
#include "turbo/source.h"

#include <benchmark/benchmark.h>

#ifndef TURBO_MESHES_DIR
#error "TURBO_MESHES_DIR must name the meshes/ folder"
#endif

namespace {

const turbo::LayerStack& mapped_rotor88() {
    static const turbo::LayerStack st = [] {
        turbo::SourceOptions o;
        const turbo::BladeSurface blade(turbo::read_blade(std::string(TURBO_MESHES_DIR) + "/rotor88.blade"));
        turbo::LayerStack s = turbo::build_source(blade, o);
        turbo::map_layers(s, turbo::MapOptions{});
        return s;
    }();
    return st;
}

void Smooth(benchmark::State& state) {
    const turbo::LayerStack& base = mapped_rotor88();
    turbo::SmoothOptions o;
    o.threads = static_cast<int>(state.range(0));
    double updates = 0.0, moves = 0.0;
    for (auto _ : state) {
        state.PauseTiming();
        turbo::LayerStack st = base;
        state.ResumeTiming();
        const auto reps = turbo::smooth_layers(st, o);
        updates = moves = 0.0;
        for (const auto& r : reps) {
            updates += static_cast<double>(r.movable) * r.sweeps;
            moves += r.moves;
        }
        benchmark::DoNotOptimize(st.coordinates(base.layer_count() - 1).data());
    }
    state.counters["updates"] = updates;
    state.counters["moves"] = moves;
    // Process CPU time is measured (all threads), so this is per thread.
    state.counters["updates_per_s_per_thread"] =
        benchmark::Counter(updates / o.threads, benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

// Argument: threads. Wall time (UseRealTime) for the speedup; process CPU time for the rates.
BENCHMARK(Smooth)->Arg(1)->Arg(2)->MeasureProcessCPUTime()->UseRealTime()->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
