#include "turbo/error.h"
#include "turbo/improve.h"
#include "turbo/map.h"
#include "turbo/preset.h"
#include "turbo/quality.h"
#include "turbo/smooth.h"
#include "turbo/source.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace turbo;

namespace {

LayerStack mapped_rotor(int layers) {
    SourceOptions so;
    so.layers = layers;
    so.tuning.source_span = 0.0;  // the hub: the paper's source layer
    LayerStack st = build_source(BladeSurface(generate_blade(preset("rotor88"))), so);
    MapOptions mo;
    mo.method = MapMethod::background;  // the paper's mapping, which leaves inverted cells
    map_layers(st, mo);
    return st;
}

// The corners' theta on layer k: the inlet (or outlet) line runs between its two corners.
std::pair<double, double> line_range(const LayerStack& st, int k, double m) {
    double lo = 1e300, hi = -1e300;
    for (const auto v : st.mesh().vertices())
        if (st.role(v) == VertexRole::corner && st.point(k, v).x() == m) {
            lo = std::min(lo, st.point(k, v).y());
            hi = std::max(hi, st.point(k, v).y());
        }
    return {lo, hi};
}

}  // namespace

// The paper's resolution (51 layers, source at the hub, background mapping): every layer's min
// tau never decreases from sweep to sweep and ends above where it started with no inverted
// triangle; O-grid and corner nodes stay; periodic pairs stay one pitch apart to 1e-12; inlet
// and outlet nodes stay on their lines.
TEST(Smooth, EveryRotorLayerImprovesMonotonicallyWithRolesKept) {
    LayerStack st = mapped_rotor(51);
    const LayerStack mapped = st;
    SmoothOptions o;
    o.threads = 2;
    const std::vector<SmoothReport> reps = smooth_layers(st, o);
    ASSERT_EQ(reps.size(), 51u);
    const double P = st.period();
    int periodic_moves = 0, slide_moves = 0, inverted_before = 0;
    for (const SmoothReport& r : reps) {
        ASSERT_TRUE(r.smoothed);
        ASSERT_FALSE(r.min_tau_per_sweep.empty());
        double prev = r.min_tau_before;
        for (double t : r.min_tau_per_sweep) {
            EXPECT_GE(t, prev) << "layer " << r.layer;
            prev = t;
        }
        EXPECT_GT(r.min_tau_after, r.min_tau_before) << "layer " << r.layer;
        EXPECT_EQ(r.inverted_after, 0) << "layer " << r.layer;
        EXPECT_EQ(r.empty_kernels, 0) << "layer " << r.layer;
        periodic_moves += r.periodic_moves;
        slide_moves += r.slide_moves;
        inverted_before += r.inverted_before;
    }
    EXPECT_GT(inverted_before, 0);  // the mapping left something to repair
    EXPECT_GT(periodic_moves, 0);
    EXPECT_GT(slide_moves, 0);
    const TriMesh& m = st.mesh();
    for (int k = 0; k < st.layer_count(); ++k) {
        for (const auto v : m.vertices()) {
            const VertexRole role = st.role(v);
            const Vec2 p = st.point(k, v), p0 = mapped.point(k, v);
            if (role == VertexRole::interface || role == VertexRole::corner) {
                EXPECT_EQ(p, p0) << "layer " << k << " vertex " << v.idx();
            } else if (role == VertexRole::periodic_lower) {
                const Vec2 q = st.point(k, OpenMesh::VertexHandle(st.partner(v)));
                EXPECT_NEAR(q.x() - p.x(), 0.0, 1e-12 * P) << "layer " << k << " vertex " << v.idx();
                EXPECT_NEAR(q.y() - p.y(), P, 1e-12 * P) << "layer " << k << " vertex " << v.idx();
            } else if (role == VertexRole::inlet || role == VertexRole::outlet) {
                EXPECT_EQ(p.x(), p0.x()) << "layer " << k << " vertex " << v.idx();  // on the line m' = const
                const auto [lo, hi] = line_range(st, k, p.x());
                EXPECT_GT(p.y(), lo);
                EXPECT_LT(p.y(), hi);
            }
        }
    }
    // The quality module agrees: nothing inverted, pairs exact.
    for (const auto& lq : stack_quality(st)) {
        EXPECT_EQ(lq.inverted, 0) << "layer " << lq.layer;
        EXPECT_LE(lq.periodic_error, 1e-12 * P) << "layer " << lq.layer;
    }
}

TEST(Smooth, SameResultForAnyThreadCountAndLayerByLayer) {
    LayerStack a = mapped_rotor(11);
    LayerStack b = a, c = a;
    SmoothOptions o;
    o.iterations = 20;
    smooth_layers(a, o);
    o.threads = 2;
    smooth_layers(b, o);
    o.threads = 1;
    for (int k = 0; k < c.layer_count(); ++k) smooth_layer(c, k, o);
    for (int k = 0; k < a.layer_count(); ++k) {
        EXPECT_EQ(a.coordinates(k), b.coordinates(k)) << "layer " << k;
        EXPECT_EQ(a.coordinates(k), c.coordinates(k)) << "layer " << k;
    }
}

TEST(Smooth, NoPeriodicAndNoSlideKeepThoseNodes) {
    LayerStack st = mapped_rotor(11);
    const LayerStack mapped = st;
    SmoothOptions o;
    o.periodic = false;
    o.slide = false;
    o.iterations = 20;
    for (const SmoothReport& r : smooth_layers(st, o)) {
        EXPECT_EQ(r.periodic_moves, 0);
        EXPECT_EQ(r.slide_moves, 0);
        EXPECT_GT(r.moves, 0);
    }
    for (int k = 0; k < st.layer_count(); ++k)
        for (const auto v : st.mesh().vertices())
            if (st.role(v) != VertexRole::interior) {
                EXPECT_EQ(st.point(k, v), mapped.point(k, v));
            }
}

namespace {
// The largest turn of the periodic rib on each layer.
std::vector<double> rib_turns(const LayerStack& st) {
    std::vector<double> out;
    for (const LayerQuality& q : stack_quality(st)) out.push_back(q.rib_turning);
    return out;
}
}  // namespace

// Periodic pairs move (and their ribs with them), but no rib turns by more than the limit at a
// node unless it did so before; without the limit the paper's free moves zigzag the ribs.
TEST(Smooth, PeriodicRibsStayWithinTheirTurnLimit) {
    LayerStack limited = mapped_rotor(11);
    LayerStack free = limited;
    const std::vector<double> before = rib_turns(limited);
    SmoothOptions o;
    o.iterations = 30;
    int moves = 0;
    for (const SmoothReport& r : smooth_layers(limited, o)) moves += r.periodic_moves;
    EXPECT_GT(moves, 0);
    o.tuning.rib_turn = 0.0;
    smooth_layers(free, o);
    const std::vector<double> after = rib_turns(limited), zigzag = rib_turns(free);
    double most_free = 0.0;
    for (std::size_t k = 0; k < after.size(); ++k) {
        EXPECT_LE(after[k], std::max(15.0, before[k]) + 1e-9) << "layer " << k;
        most_free = std::max(most_free, zigzag[k]);
    }
    EXPECT_GT(most_free, 30.0);
    for (const LayerQuality& q : stack_quality(limited)) EXPECT_LE(q.periodic_error, 1e-12 * limited.period());
}

TEST(Smooth, RejectsMissingOrUnsetLayersAndBadOptions) {
    SourceOptions so;
    so.layers = 5;
    so.tuning.source_span = 0.0;  // the hub: the paper's source layer
    LayerStack st = build_source(BladeSurface(generate_blade(preset("rotor88"))), so);
    EXPECT_THROW(smooth_layer(st, 42), InvalidInputError);
    EXPECT_THROW(smooth_layer(st, 3), InvalidInputError);  // only the source layer is set
    const auto reps = smooth_layers(st);
    for (const auto& r : reps) EXPECT_EQ(r.smoothed, r.layer == st.source_layer);
    SmoothOptions o;
    o.tuning.trials = 0;
    EXPECT_THROW(smooth_layers(st, o), InvalidInputError);
    o = {};
    o.tolerance = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(smooth_layers(st, o), InvalidInputError);
    for (double turn : {-1.0, 90.0, std::numeric_limits<double>::quiet_NaN()}) {
        o = {};
        o.tuning.rib_turn = turn;
        EXPECT_THROW(smooth_layers(st, o), InvalidInputError) << turn;
    }
}

namespace {

// An n x n grid of the unit square, two triangles per cell, interior nodes displaced by a
// deterministic pattern (one of them across its neighbour, so a triangle is inverted).
PlanarMesh perturbed_grid(int n) {
    PlanarMesh m;
    const double h = 1.0 / (n - 1);
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            Vec2 p(i * h, j * h);
            if (i > 0 && j > 0 && i < n - 1 && j < n - 1)
                p += 0.35 * h * Vec2(std::sin(7.0 * i + 3.0 * j), std::cos(5.0 * i - 2.0 * j));
            m.points.push_back(p);
        }
    m.points[static_cast<std::size_t>(2 + n * 2)] += Vec2(1.2 * h, 0.0);
    for (int j = 0; j + 1 < n; ++j)
        for (int i = 0; i + 1 < n; ++i) {
            const int a = i + n * j, b = a + 1, c = a + n, d = c + 1;
            m.triangles.push_back({a, b, d});
            m.triangles.push_back({a, d, c});
        }
    return m;
}

}  // namespace

TEST(Smooth, PlanarMeshImprovesWithItsBoundaryFixed) {
    PlanarMesh m = perturbed_grid(9);
    const PlanarMesh before = m;
    const SmoothReport r = smooth_planar(m);
    EXPECT_GT(r.inverted_before, 0);
    EXPECT_EQ(r.inverted_after, 0);
    EXPECT_GT(r.min_tau_after, r.min_tau_before);
    EXPECT_GT(r.min_tau_after, 0.5);
    EXPECT_EQ(r.movable, 49);
    for (std::size_t v = 0; v < m.points.size(); ++v) {
        const int i = static_cast<int>(v) % 9, j = static_cast<int>(v) / 9;
        if (i == 0 || j == 0 || i == 8 || j == 8) {
            EXPECT_EQ(m.points[v], before.points[v]) << "boundary vertex " << v;
        }
    }
    // The same mesh mirrored (clockwise) is smoothed to the mirror image, bit for bit.
    PlanarMesh mirrored = before;
    for (Vec2& p : mirrored.points) p.y() = -p.y();
    smooth_planar(mirrored);
    for (std::size_t v = 0; v < m.points.size(); ++v) {
        EXPECT_EQ(mirrored.points[v].x(), m.points[v].x());
        EXPECT_EQ(mirrored.points[v].y(), -m.points[v].y());
    }
}

TEST(Smooth, PlanarMeshChecksNameTheEntity) {
    auto expect_error = [](PlanarMesh m, const std::string& fragment) {
        try {
            check_planar_mesh(m);
            ADD_FAILURE() << "accepted: " << fragment;
        } catch (const InvalidInputError& e) {
            EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
        }
    };
    const PlanarMesh ok = perturbed_grid(4);
    EXPECT_NO_THROW(check_planar_mesh(ok));
    PlanarMesh m = ok;
    m.triangles[3][1] = 99;
    expect_error(m, "face 3: vertex index 99 out of range");
    m = ok;
    m.triangles[2] = {1, 1, 5};
    expect_error(m, "face 2 repeats a vertex");
    m = ok;
    m.triangles.push_back(m.triangles[0]);  // a third triangle on its edges
    expect_error(m, "face 18: edge");
    m = ok;
    m.points[5].x() = std::numeric_limits<double>::quiet_NaN();
    expect_error(m, "vertex 5 has a non-finite coordinate");
    // Two fans meeting at one vertex (a bow tie).
    PlanarMesh bow;
    bow.points = {{0, 0}, {1, -1}, {1, 1}, {-1, 1}, {-1, -1}};
    bow.triangles = {{0, 1, 2}, {0, 3, 4}};
    expect_error(bow, "vertex 0 is not manifold");
}

// A tangled submesh can raise its min tau by sending its node far away (tau does not see
// scale): random blade 74's tip layer, mapped from the mid-span source at once, sent a periodic
// pair to 1e42 over the rounds of smoothing and swapping. Nodes now stay near their rings:
// every coordinate finite and every pair one pitch apart, tangled layers and all.
TEST(Smooth, TangledLayersKeepTheirNodesNearTheirRings) {
    SourceOptions so;
    const RandomBlade rb = random_blade(74);
    so.layers = rb.layers;
    LayerStack st = build_source(BladeSurface(generate_blade(rb.design)), so);
    map_layers(st, MapOptions{});
    ImproveOptions io;
    io.angles = false;
    io.smooth.threads = 2;
    smooth_layers(st, io.smooth);
    ASSERT_GT(overall_quality(st).inverted, 0) << "the test needs tangled layers";
    smooth_and_swap(st, io);
    for (int k = 0; k < st.layer_count(); ++k)
        for (const auto& p : st.coordinates(k))
            ASSERT_TRUE(std::isfinite(p[0]) && std::isfinite(p[1])) << "layer " << k;
    for (const auto& q : stack_quality(st)) EXPECT_LE(q.periodic_error, 1e-12 * st.period()) << "layer " << q.layer;
}
