#include "turbo/endwall.h"
#include "turbo/pipeline.h"
#include "turbo/preset.h"
#include "turbo/stack_io.h"
#include "turbo/volume_stats.h"

#include <gtest/gtest.h>

#include <sstream>

using namespace turbo;

namespace {
MeshOptions clustered(double cluster) {
    MeshOptions o;
    o.source.layers = 21;
    o.source.cluster = cluster;
    o.source.ogrid.first_cell = 1e-4;
    o.source.ogrid.nj = 24;
    o.refine.add = 100;
    return o;
}
}  // namespace

// Layers 2e-4 of the span apart at the endwalls: the layers near them follow their neighbour,
// the volume mesh is certified and its cells keep TurboGrid's face angles (15 .. 165 deg).
TEST(Endwall, ClusteredLayersGiveSquareCells) {
    for (const char* name : {"rotor88", "flared"}) {
        const MeshResult r = mesh_blade(generate_blade(preset(name)), clustered(2e-4));
        EXPECT_FALSE(r.report.endwall.layers.empty()) << name;
        EXPECT_GT(r.report.endwall.hub_zone, 0.0) << name;
        EXPECT_GT(r.report.endwall.shroud_zone, 0.0) << name;
        const VolumeStats s = volume_stats(r.volume);
        EXPECT_GE(s.prism.min_face_angle, 15.0) << name;
        EXPECT_LE(s.prism.max_face_angle, 165.0) << name;
        EXPECT_GE(s.hex.min_face_angle, 15.0) << name;
        EXPECT_LE(s.hex.max_face_angle, 165.0) << name;
        EXPECT_GT(r.report.min_tau, 0.35) << name;
    }
}

// Evenly spaced layers have no zone: follow_endwalls leaves the stack as it is, to the bit.
TEST(Endwall, EvenLayersAreUntouched) {
    MeshOptions o = clustered(0.0);
    o.volume = false;
    MeshResult r = mesh_blade(generate_blade(preset("cascade")), o);
    std::ostringstream before, after;
    write_stack(before, r.stack);
    const EndwallReport rep = follow_endwalls(r.stack);
    write_stack(after, r.stack);
    EXPECT_TRUE(rep.layers.empty());
    EXPECT_EQ(rep.hub_zone, 0.0);
    EXPECT_TRUE(before.str() == after.str());
}
