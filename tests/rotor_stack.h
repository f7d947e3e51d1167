#pragma once
// rotor88 stacks built in code for the tests: the source mesh on every layer by the default
// mapping, then smoothed and swapped with the given options.

#include "turbo/improve.h"
#include "turbo/map.h"
#include "turbo/preset.h"
#include "turbo/source.h"

namespace turbo::test {

/// rotor88 at the source defaults with \p layers layers, mapped, then smooth_and_swap(io) on 2
/// threads.
inline LayerStack improved_rotor(int layers, ImproveOptions io = {}) {
    SourceOptions so;
    so.layers = layers;
    LayerStack st = build_source(BladeSurface(generate_blade(preset("rotor88"))), so);
    map_layers(st, MapOptions{});
    io.smooth.threads = 2;
    smooth_and_swap(st, io);
    return st;
}

}  // namespace turbo::test
