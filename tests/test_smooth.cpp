#include "turbo/error.h"
#include "turbo/map.h"
#include "turbo/preset.h"
#include "turbo/quality.h"
#include "turbo/smooth.h"
#include "turbo/source.h"

#include <gtest/gtest.h>

using namespace turbo;

TEST(Smooth, RotorLayersImproveMonotonicallyAndBoundaryStays) {
    SourceOptions so;
    so.layers = 11;
    LayerStack st = build_source(BladeSurface(generate_blade(preset("rotor88"))), so);
    MapOptions mo;
    mo.method = MapMethod::background;
    map_layers(st, mo);
    const LayerStack mapped = st;
    for (int k : {5, 10}) {
        const SmoothReport r = smooth_layer(st, k);
        ASSERT_FALSE(r.min_tau_per_sweep.empty());
        double prev = r.min_tau_before;
        for (double t : r.min_tau_per_sweep) {
            EXPECT_GE(t, prev) << "layer " << k;  // never decreases from sweep to sweep
            prev = t;
        }
        EXPECT_GT(r.min_tau_after, r.min_tau_before) << "layer " << k;
        EXPECT_GT(r.moves, 0);
        for (const auto v : st.mesh().vertices()) {
            if (st.role(v) != VertexRole::interior) {
                EXPECT_EQ(st.point(k, v), mapped.point(k, v));
            }
        }
    }
    EXPECT_THROW(smooth_layer(st, 42), InvalidInputError);
}
