// Benchmarks of mapping (turbo-map): the three methods on rotor88 at the paper's resolution (51
// layers, 480 source nodes, 120 ring nodes) and at 201 layers with a ten times denser source
// mesh (4800 nodes; the O-grid ring densified to 380 nodes with it). Reports the time per
// mapped node (interior nodes x target layers).
// Run: build/tests/bench/bench_map
#include "turbo/blade_io.h"
#include "turbo/map.h"
#include "turbo/source.h"

#include <benchmark/benchmark.h>

#include <map>

#ifndef TURBO_MESHES_DIR
#error "TURBO_MESHES_DIR must name the meshes/ folder"
#endif

namespace {

const turbo::LayerStack& stack(int layers, int nodes) {
    static std::map<std::pair<int, int>, turbo::LayerStack> cache;
    auto it = cache.find({layers, nodes});
    if (it == cache.end()) {
        turbo::SourceOptions o;
        o.layers = layers;
        o.source_nodes = nodes;
        o.ogrid.ni = nodes > 1000 ? 380 : 120;
        const turbo::BladeSurface blade(turbo::read_blade(std::string(TURBO_MESHES_DIR) + "/rotor88.blade"));
        it = cache.emplace(std::pair{layers, nodes}, turbo::build_source(blade, o)).first;
    }
    return it->second;
}

void Map(benchmark::State& state, turbo::MapMethod method) {
    const turbo::LayerStack& base = stack(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
    turbo::MapOptions o;
    o.method = method;
    o.threads = static_cast<int>(state.range(2));
    int interior = 0;
    for (const auto v : base.mesh().vertices()) interior += base.role(v) == turbo::VertexRole::interior;
    const double mapped = static_cast<double>(interior) * (base.layer_count() - 1);
    for (auto _ : state) {
        state.PauseTiming();
        turbo::LayerStack st = base;
        state.ResumeTiming();
        turbo::map_layers(st, o);
        benchmark::DoNotOptimize(st.coordinates(base.layer_count() - 1).data());
    }
    state.counters["mapped_nodes"] = mapped;
    state.counters["per_node"] =
        benchmark::Counter(mapped, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
void MapBackground(benchmark::State& state) { Map(state, turbo::MapMethod::background); }
void MapPatched(benchmark::State& state) { Map(state, turbo::MapMethod::patched); }
void MapHarmonic(benchmark::State& state) { Map(state, turbo::MapMethod::harmonic); }

}  // namespace

// Arguments: layers, source nodes, threads.
BENCHMARK(MapBackground)->Args({51, 480, 1})->Args({201, 4800, 1})->Args({201, 4800, 2})->Unit(benchmark::kMillisecond);
BENCHMARK(MapPatched)->Args({51, 480, 1})->Args({201, 4800, 1})->Args({201, 4800, 2})->Unit(benchmark::kMillisecond);
BENCHMARK(MapHarmonic)->Args({51, 480, 1})->Args({201, 4800, 1})->Args({201, 4800, 2})->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
