// Benchmarks of the source stage: what `turbo-source meshes/rotor88.blade` does, piece by piece
// and whole. Run: build/tests/bench/bench_source
#include "turbo/blade_io.h"
#include "turbo/source.h"
#include "turbo/stack_io.h"

#include <benchmark/benchmark.h>

#include <sstream>

#ifndef TURBO_MESHES_DIR
#error "TURBO_MESHES_DIR must name the meshes/ folder"
#endif

namespace {

const std::string rotor = std::string(TURBO_MESHES_DIR) + "/rotor88.blade";

void ReadBlade(benchmark::State& state) {
    for (auto _ : state) benchmark::DoNotOptimize(turbo::read_blade(rotor));
}
BENCHMARK(ReadBlade)->Unit(benchmark::kMillisecond);

void BuildSource(benchmark::State& state) {
    const turbo::BladeSurface blade(turbo::read_blade(rotor));
    turbo::SourceOptions o;
    o.layers = static_cast<int>(state.range(0));
    for (auto _ : state) benchmark::DoNotOptimize(turbo::build_source(blade, o));
    state.counters["layers"] = static_cast<double>(o.layers);
}
BENCHMARK(BuildSource)->Arg(51)->Arg(201)->Unit(benchmark::kMillisecond);

void WriteReadStack(benchmark::State& state) {
    const turbo::LayerStack st = turbo::build_source(turbo::BladeSurface(turbo::read_blade(rotor)), {});
    std::size_t bytes = 0;
    for (auto _ : state) {
        std::ostringstream os;
        turbo::write_stack(os, st);
        std::istringstream is(os.str());
        benchmark::DoNotOptimize(turbo::read_stack(is, "bench"));
        bytes = os.str().size();
    }
    state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(WriteReadStack)->Unit(benchmark::kMillisecond);

// The whole job of turbo-source at its defaults: blade file in, stack bytes out.
void TurboSourceJob(benchmark::State& state) {
    for (auto _ : state) {
        const turbo::BladeSurface blade(turbo::read_blade(rotor));
        std::ostringstream os;
        turbo::write_stack(os, turbo::build_source(blade, {}));
        benchmark::DoNotOptimize(os.str().size());
    }
}
BENCHMARK(TurboSourceJob)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
