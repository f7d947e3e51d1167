// Angle polishing (polish_angles), the layer-by-layer NodeSmoother, and the size field's search.
#include "turbo/error.h"
#include "turbo/improve.h"
#include "turbo/map.h"
#include "turbo/polish.h"
#include "turbo/preset.h"
#include "turbo/quality.h"
#include "turbo/refine.h"
#include "turbo/size_field.h"
#include "turbo/smooth.h"
#include "turbo/source.h"

#include <gtest/gtest.h>

#include "rotor_stack.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

using namespace turbo;

namespace {

// rotor88, mapped and smoothed and swapped without the polish: angles well out of 15 .. 135.
LayerStack rotor_ms_es(int layers) {
    ImproveOptions io;
    io.angles = false;
    io.relax = false;  // the relaxation leaves too few triangles out of the bounds to test on
    return test::improved_rotor(layers, io);
}

struct Angles {
    int outside = 0;
    double smallest = 180.0, largest = 0.0;
};

Angles layer_angles(const LayerStack& st, int k, double lo, double hi) {
    Angles a;
    for (const auto f : st.mesh().faces()) {
        const auto c = face_corners(st, k, f);
        const auto ang = angles_deg(c[0], c[1], c[2]);
        const double s = std::min({ang[0], ang[1], ang[2]}), l = std::max({ang[0], ang[1], ang[2]});
        a.smallest = std::min(a.smallest, s);
        a.largest = std::max(a.largest, l);
        a.outside += s < lo || l > hi;
    }
    return a;
}

}  // namespace

// On every layer: no min tau lower, nothing inverted, the worst angle score no lower (higher
// where any triangle was out of the bounds); fewer triangles out of the bounds in all; only
// interior nodes move; periodic pairs exact; the report's counts are the measured ones.
TEST(Polish, AnglesImproveAndNoLayersMinTauFalls) {
    LayerStack st = rotor_ms_es(5);
    const LayerStack before = st;
    PolishOptions o;
    o.threads = 2;
    const PolishReport r = polish_angles(st, o);
    const auto qb = stack_quality(before), qa = stack_quality(st);
    int outside_before = 0, outside_after = 0;
    for (int k = 0; k < st.layer_count(); ++k) {
        const auto& b = qb[static_cast<std::size_t>(k)];
        const auto& a = qa[static_cast<std::size_t>(k)];
        EXPECT_GE(a.min_tau, b.min_tau) << "layer " << k;
        EXPECT_EQ(a.inverted, 0) << "layer " << k;
        EXPECT_LE(a.periodic_error, 1e-12 * st.period()) << "layer " << k;
        const Angles ab = layer_angles(before, k, o.min_angle, o.max_angle);
        const Angles aa = layer_angles(st, k, o.min_angle, o.max_angle);
        outside_before += ab.outside;
        outside_after += aa.outside;
        const double score_before = std::min(ab.smallest / o.min_angle, (180.0 - ab.largest) / (180.0 - o.max_angle));
        const double score_after = std::min(aa.smallest / o.min_angle, (180.0 - aa.largest) / (180.0 - o.max_angle));
        EXPECT_GE(score_after, score_before) << "layer " << k;  // a move never lowers its triangles' worst score
        if (ab.outside > 0) {
            EXPECT_GT(score_after, score_before) << "layer " << k;
        }
    }
    ASSERT_GT(outside_before, 0) << "the test needs triangles out of the bounds";
    EXPECT_LT(outside_after, outside_before);
    EXPECT_EQ(r.outside_before, outside_before);
    EXPECT_EQ(r.outside_after, outside_after);
    EXPECT_GT(r.moves, 0);
    for (const auto v : st.mesh().vertices()) {
        if (st.role(v) == VertexRole::interior) continue;
        for (int k = 0; k < st.layer_count(); ++k) EXPECT_EQ(st.point(k, v), before.point(k, v));
    }
}

// Loose bounds the mesh already meets: nothing moves. Threads and layer lists do not change the
// result.
TEST(Polish, NothingToDoAndSameForAnyThreadCount) {
    LayerStack st = rotor_ms_es(4);
    {
        LayerStack copy = st;
        PolishOptions loose;
        loose.min_angle = 1.0;
        loose.max_angle = 179.0;
        const PolishReport r = polish_angles(copy, loose);
        EXPECT_EQ(r.moves, 0);
        EXPECT_EQ(r.outside_before, 0);
        for (int k = 0; k < st.layer_count(); ++k) EXPECT_EQ(copy.coordinates(k), st.coordinates(k));
    }
    LayerStack one = st, two = st, by_layer = st;
    PolishOptions o;
    polish_angles(one, o);
    o.threads = 2;
    polish_angles(two, o);
    o.threads = 1;
    for (int k = 0; k < st.layer_count(); ++k) {
        o.layers = {k};
        polish_angles(by_layer, o);
    }
    for (int k = 0; k < st.layer_count(); ++k) {
        EXPECT_EQ(one.coordinates(k), two.coordinates(k)) << "layer " << k;
        EXPECT_EQ(one.coordinates(k), by_layer.coordinates(k)) << "layer " << k;
    }
}

TEST(Polish, RejectsBadOptions) {
    LayerStack st = rotor_ms_es(2);
    auto bad = [&](auto change) {
        PolishOptions o;
        change(o);
        EXPECT_THROW(polish_angles(st, o), InvalidInputError);
    };
    bad([](PolishOptions& o) { o.min_angle = 0.0; });
    bad([](PolishOptions& o) { o.min_angle = 60.0; });
    bad([](PolishOptions& o) { o.max_angle = 60.0; });
    bad([](PolishOptions& o) { o.max_angle = 180.0; });
    bad([](PolishOptions& o) { o.min_angle = std::numeric_limits<double>::quiet_NaN(); });
    bad([](PolishOptions& o) { o.tuning.sweeps = -1; });
    bad([](PolishOptions& o) { o.threads = 0; });
    bad([](PolishOptions& o) { o.layers = {7}; });
}

// smooth_and_swap polishes by default: its angles end no worse than without, its min tau not
// lower.
TEST(Polish, SmoothAndSwapPolishesByDefault) {
    SourceOptions so;
    so.layers = 4;
    LayerStack plain = build_source(BladeSurface(generate_blade(preset("rotor88"))), so);
    map_layers(plain, MapOptions{});
    LayerStack polished = plain;
    ImproveOptions io;
    io.angles = false;
    io.relax = false;  // the polish on the node-by-node state (the relaxation has its own tests)
    const ImproveReport rp = smooth_and_swap(plain, io);
    io.angles = true;
    const ImproveReport rq = smooth_and_swap(polished, io);
    EXPECT_GE(rq.min_tau_after, rp.min_tau_after);
    EXPECT_GT(rq.polish.moves, 0);
    // The polish works on the extreme angles (a compass search on an angle score), which it
    // moves toward the bounds; the count of triangles outside them may go either way.
    EXPECT_GT(rq.polish.min_angle_after, rq.polish.min_angle_before);
    EXPECT_LT(rq.polish.max_angle_after, rq.polish.max_angle_before);
    const OverallQuality a = overall_quality(plain), b = overall_quality(polished);
    EXPECT_GT(b.min_angle, a.min_angle);
    EXPECT_LT(b.max_angle, a.max_angle);
}

// NodeSmoother gives each layer exactly what smooth_layers gives it, in any order of layers.
TEST(NodeSmoother, SameAsSmoothLayers) {
    SourceOptions so;
    so.layers = 4;
    LayerStack st = build_source(BladeSurface(generate_blade(preset("rotor88"))), so);
    map_layers(st, MapOptions{});
    SmoothOptions o;
    o.iterations = 20;
    // A few interior nodes, a periodic pair's lower node and an inlet node.
    for (const auto v : st.mesh().vertices()) {
        const VertexRole r = st.role(v);
        if ((r == VertexRole::interior && v.idx() % 37 == 0) || (r == VertexRole::periodic_lower && v.idx() % 5 == 0) ||
            (r == VertexRole::inlet && v.idx() % 3 == 0))
            o.nodes.push_back(v.idx());
    }
    ASSERT_GT(o.nodes.size(), 10u);
    LayerStack whole = st, by_layer = st;
    smooth_layers(whole, o);
    const NodeSmoother smoother(by_layer, o);
    for (int k = st.layer_count() - 1; k >= 0; --k) smoother.run(by_layer, k);
    for (int k = 0; k < st.layer_count(); ++k) {
        EXPECT_EQ(whole.coordinates(k), by_layer.coordinates(k)) << "layer " << k;
        EXPECT_NE(whole.coordinates(k), st.coordinates(k)) << "layer " << k << ": nothing moved";
    }
    SmoothOptions none = o;
    none.nodes.clear();
    EXPECT_THROW(NodeSmoother(st, none), InvalidInputError);
    EXPECT_THROW(smoother.run(by_layer, st.layer_count()), InvalidInputError);
}

// The size field's outward search returns exactly the minimum over every ring node and image.
TEST(Refine, SizeFieldSearchEqualsBruteForce) {
    SourceOptions so;
    so.layers = 3;
    LayerStack st = build_source(BladeSurface(generate_blade(preset("rotor88"))), so);
    map_layers(st, MapOptions{});
    const double grading = 0.8;
    const SizeField field(st, grading);
    std::mt19937 rng(7);
    for (int k = 0; k < st.layer_count(); ++k) {
        double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300;
        for (const auto v : st.mesh().vertices()) {
            const Vec2 p = st.point(k, v);
            lo_x = std::min(lo_x, p.x());
            hi_x = std::max(hi_x, p.x());
            lo_y = std::min(lo_y, p.y());
            hi_y = std::max(hi_y, p.y());
        }
        std::uniform_real_distribution<double> ux(lo_x - 0.1, hi_x + 0.1), uy(lo_y, hi_y), tiny(-1e-9, 1e-9);
        const int ni = st.ni();
        auto brute_force = [&](const Vec2& x) {
            double best = std::numeric_limits<double>::infinity();
            for (const double shift : {0.0, st.period(), -st.period()}) {
                const Vec2 y(x.x(), x.y() - shift);
                for (int i = 0; i < ni; ++i) {
                    const Vec2 r = st.point(k, OpenMesh::VertexHandle(i));
                    const Vec2 a = st.point(k, OpenMesh::VertexHandle((i + 1) % ni));
                    const Vec2 b = st.point(k, OpenMesh::VertexHandle((i + ni - 1) % ni));
                    const double h = 0.5 * ((a - r).norm() + (r - b).norm());
                    best = std::min(best, h + grading * (y - r).norm());
                }
            }
            return best;
        };
        for (int n = 0; n < 500; ++n) {
            const Vec2 x(ux(rng), uy(rng));
            ASSERT_EQ(field.at(k, x), brute_force(x)) << "layer " << k << " at " << x.transpose();
        }
        // At the ring nodes and their periodic images, exactly and a hair away: near ties, where
        // a bound off by a rounding at the pitch's size would prune the best node.
        for (int i = 0; i < ni; ++i)
            for (const double shift : {0.0, st.period(), -st.period()}) {
                const Vec2 r = st.point(k, OpenMesh::VertexHandle(i)) + Vec2(0.0, shift);
                for (const Vec2& x : {r, Vec2(r + Vec2(tiny(rng), tiny(rng)))})
                    ASSERT_EQ(field.at(k, x), brute_force(x))
                        << "layer " << k << " near node " << i << " at " << x.transpose();
            }
    }
    for (const double bad :
         {0.0, -0.8, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
        EXPECT_THROW(SizeField(st, bad), InvalidInputError) << bad;
    }
}
