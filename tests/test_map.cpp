#include "turbo/background.h"
#include "turbo/blade_io.h"
#include "turbo/error.h"
#include "turbo/map.h"
#include "turbo/preset.h"
#include "turbo/quality.h"
#include "turbo/source.h"

#include <gtest/gtest.h>

#include <random>

using namespace turbo;

namespace {

// The paper's set-up: the source on the hub, the ribs along the camber-line angles (up to 60
// deg) and not smoothed, the hardest case for the mappings.
LayerStack make_stack(const std::string& name, int layers) {
    SourceOptions o;
    o.layers = layers;
    o.tuning.source_span = 0.0;
    o.tuning.periodic_angle_limit = 60.0;
    o.tuning.rib_smoothing = 0.0;
    return build_source(BladeSurface(generate_blade(preset(name))), o);
}

const LayerStack& rotor_stack() {  // the paper's resolution: 51 layers, 480 source nodes
    static const LayerStack st = make_stack("rotor88", 51);
    return st;
}

// The stack with layer k's boundary replaced by x -> A x + b of the source layer's boundary.
LayerStack with_affine_layer(const LayerStack& base, int k, const Eigen::Matrix2d& A, const Vec2& b) {
    LayerStack st = base;
    for (const auto v : st.mesh().vertices())
        if (st.role(v) != VertexRole::interior) st.set_point(k, v, A * st.point(st.source_layer, v) + b);
    return st;
}

double max_interior_difference(const LayerStack& st, int k, const Eigen::Matrix2d& A, const Vec2& b) {
    double err = 0.0;
    for (const auto v : st.mesh().vertices())
        if (st.role(v) == VertexRole::interior)
            err = std::max(err, (st.point(k, v) - (A * st.point(st.source_layer, v) + b)).norm());
    return err;
}

}  // namespace

TEST(Bilinear, InverseOnSkewedCellsIsExact) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(0.0, 1.0), J(-0.35, 0.35);
    int cells = 0;
    for (int n = 0; n < 2000; ++n) {
        // A unit square with jittered corners, sheared, stretched and rotated: skewed and
        // non-parallelogram, but not folded.
        std::array<Vec2, 4> c{Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1)};
        for (Vec2& p : c) p += Vec2(J(rng), J(rng));
        Eigen::Matrix2d M;
        M << 3.0 * U(rng) + 0.1, 4.0 * U(rng) - 2.0, 0.0, 0.2 + U(rng);
        for (Vec2& p : c) p = M * p + Vec2(100.0, -50.0);
        bool convex = true;
        for (int r = 0; r < 4; ++r) convex = convex && cross(c[(r + 1) % 4] - c[r], c[(r + 3) % 4] - c[r]) > 0.0;
        if (!convex) continue;
        ++cells;
        for (int s = 0; s < 5; ++s) {
            const double u = U(rng), v = U(rng);
            const auto uv = invert_bilinear(c, bilinear(c, u, v));
            ASSERT_TRUE(uv.has_value());
            EXPECT_NEAR(uv->x(), u, 1e-12);
            EXPECT_NEAR(uv->y(), v, 1e-12);
        }
    }
    EXPECT_GT(cells, 500);
    // A parallelogram (the quadratic term vanishes) and a trapezoid.
    for (const std::array<Vec2, 4>& c : {std::array<Vec2, 4>{Vec2(0, 0), Vec2(2, 0), Vec2(3, 1), Vec2(1, 1)},
                                         std::array<Vec2, 4>{Vec2(0, 0), Vec2(4, 0), Vec2(3, 1), Vec2(1, 1)}}) {
        const auto uv = invert_bilinear(c, bilinear(c, 0.3, 0.8));
        ASSERT_TRUE(uv.has_value());
        EXPECT_NEAR(uv->x(), 0.3, 1e-14);
        EXPECT_NEAR(uv->y(), 0.8, 1e-14);
    }
}

TEST(Background, SixBlocksWithTheSameCountsOnEveryLayerOfEveryPreset) {
    for (const std::string& name : preset_names()) {
        const LayerStack st = make_stack(name, 11);
        const BackgroundMesh bg(st, st.source_layer);
        ASSERT_EQ(bg.block_count(), 6) << name;
        for (int k = 0; k < st.layer_count(); ++k) {
            const auto g = bg.grids(k);
            for (int b = 0; b < 6; ++b) {
                const auto& bl = bg.block(b);
                ASSERT_EQ(g[static_cast<std::size_t>(b)].size(), static_cast<std::size_t>((bl.ni + 1) * (bl.nj + 1)))
                    << name << " layer " << k << " block " << bl.name;
                for (const Vec2& p : g[static_cast<std::size_t>(b)]) ASSERT_TRUE(p.allFinite());
                // The block's corners are stack vertices on this layer.
                const Vec2 p00 = st.point(k, OpenMesh::VertexHandle(bl.sides[0].front().vertices.front()));
                EXPECT_EQ(g[static_cast<std::size_t>(b)].front(), p00);
            }
        }
        // The reference layer's grids cover the source triangles' vertices: all are located.
        const BackgroundMesh::Locator loc(bg, bg.grids(st.source_layer));
        for (const auto v : st.mesh().vertices()) {
            if (st.role(v) != VertexRole::interior) continue;
            EXPECT_TRUE(loc.locate(st.point(st.source_layer, v)).has_value()) << name << " vertex " << v.idx();
        }
    }
}

TEST(Background, SharedBlockEdgesMapTheSameFromBothSides) {
    const LayerStack& st = rotor_stack();
    const BackgroundMesh bg(st, st.source_layer);
    const int target = st.layer_count() - 1;
    const auto src = bg.grids(st.source_layer), dst = bg.grids(target);
    auto cell = [](const BackgroundMesh::Block& bl, const std::vector<Vec2>& g, int i, int j) {
        const int w = bl.ni + 1;
        return std::array<Vec2, 4>{g[static_cast<std::size_t>(i + w * j)], g[static_cast<std::size_t>(i + 1 + w * j)],
                                   g[static_cast<std::size_t>(i + 1 + w * (j + 1))],
                                   g[static_cast<std::size_t>(i + w * (j + 1))]};
    };
    auto mapped = [&](int b, int i, int j, const Vec2& x) {
        const auto uv = invert_bilinear(cell(bg.block(b), src[static_cast<std::size_t>(b)], i, j), x);
        EXPECT_TRUE(uv.has_value());
        return bilinear(cell(bg.block(b), dst[static_cast<std::size_t>(b)], i, j), uv->x(), uv->y());
    };
    // D1 is the top of "upstream lower" (block 0) and the bottom of "upstream upper" (block 1).
    const auto &b0 = bg.block(0), &b1 = bg.block(1);
    ASSERT_EQ(b0.ni, b1.ni);
    for (int i = 0; i < b0.ni; ++i) {
        const int w0 = b0.ni + 1;
        const Vec2 a = src[0][static_cast<std::size_t>(i + w0 * b0.nj)],
                   c = src[0][static_cast<std::size_t>(i + 1 + w0 * b0.nj)];
        ASSERT_EQ(a, src[1][static_cast<std::size_t>(i)]);
        const Vec2 x = a + 0.37 * (c - a);
        const Vec2 p = mapped(0, i, b0.nj - 1, x), q = mapped(1, i, 0, x);
        EXPECT_LT((p - q).norm(), 1e-12) << "D1 cell " << i;
    }
    // D3 is the first leg of the right side of block 0 and the left side of "passage lower".
    const auto& b2 = bg.block(2);
    const int C = b0.sides[1].front().cells;
    ASSERT_EQ(b2.sides[3].front().cells, C);
    for (int j = 0; j < C; ++j) {
        const int w0 = b0.ni + 1, w2 = b2.ni + 1;
        const Vec2 a = src[0][static_cast<std::size_t>(b0.ni + w0 * j)],
                   c = src[0][static_cast<std::size_t>(b0.ni + w0 * (j + 1))];
        ASSERT_EQ(a, src[2][static_cast<std::size_t>(w2 * j)]);
        const Vec2 x = a + 0.61 * (c - a);
        const Vec2 p = mapped(0, b0.ni - 1, j, x), q = mapped(2, 0, j, x);
        EXPECT_LT((p - q).norm(), 1e-12) << "D3 cell " << j;
    }
}

TEST(Map, IdentityWhereTargetEqualsSource) {
    for (const MapMethod m : {MapMethod::background, MapMethod::patched, MapMethod::harmonic}) {
        // The background method maps every layer from the source; the harmonic one from the
        // neighbour, so its exactness holds for the source's neighbour.
        const int k = m == MapMethod::harmonic ? 1 : 3;
        const Eigen::Matrix2d I = Eigen::Matrix2d::Identity();
        LayerStack st = with_affine_layer(make_stack("rotor88", 5), k, I, Vec2::Zero());
        MapOptions o;
        o.method = m;
        map_layers(st, o);
        EXPECT_LT(max_interior_difference(st, k, I, Vec2::Zero()), 1e-12) << map_method_name(m);
    }
}

TEST(Map, ExactForAnAffineChangeOfTheWholeDomain) {
    // Stretch in m', shear in theta and a shift: the period (0, P) is kept, as it must be.
    Eigen::Matrix2d A;
    A << 1.3, 0.0, 0.4, 1.0;
    const Vec2 b(0.05, -0.2);
    for (const MapMethod m : {MapMethod::background, MapMethod::patched, MapMethod::harmonic}) {
        const int k = m == MapMethod::harmonic ? 1 : 4;
        LayerStack st = with_affine_layer(make_stack("flared", 5), k, A, b);
        MapOptions o;
        o.method = m;
        MapReport rep;
        map_layers(st, o, &rep);
        EXPECT_LT(max_interior_difference(st, k, A, b), 1e-12) << map_method_name(m);
        EXPECT_EQ(rep.inverted[static_cast<std::size_t>(k)], 0);
    }
}

// At the defaults (mid-span source, smoothed ribs) the default patched mapping leaves every node
// inside its layer and no triangle inverted.
TEST(Map, RotorAtTheDefaultsPatchedIsClean) {
    LayerStack st = build_source(BladeSurface(generate_blade(preset("rotor88"))), SourceOptions{});
    MapReport rep;
    map_layers(st, MapOptions{}, &rep);
    for (const auto& q : stack_quality(st)) EXPECT_EQ(q.inverted, 0) << "layer " << q.layer;
    for (int k = 0; k < st.layer_count(); ++k) EXPECT_EQ(nodes_outside_domain(st, k), 0) << "layer " << k;
}

TEST(Map, RotorAtThePapersResolutionKeepsEveryNodeInsideItsLayer) {
    for (const MapMethod m : {MapMethod::background, MapMethod::patched, MapMethod::harmonic}) {
        LayerStack st = rotor_stack();
        MapOptions o;
        o.method = m;
        MapReport rep;
        map_layers(st, o, &rep);
        for (int k = 0; k < st.layer_count(); ++k) {
            EXPECT_TRUE(st.layer(k).interior_set);
            EXPECT_EQ(nodes_outside_domain(st, k), 0) << map_method_name(m) << " layer " << k;
            EXPECT_EQ(rep.outside[static_cast<std::size_t>(k)], 0);
        }
        // The source layer is kept as it was.
        for (const auto v : st.mesh().vertices()) EXPECT_EQ(st.point(0, v), rotor_stack().point(0, v));
        EXPECT_EQ(rep.mapped[0], 0);
        EXPECT_EQ(rep.mapped[50], 1);
    }
}

TEST(Map, PatchingRemovesTheBackgroundMappingsTanglesOnTheRotor) {
    LayerStack a = rotor_stack(), b = rotor_stack();
    MapOptions o;
    MapReport ra, rb;
    map_layers(a, o, &ra);
    o.method = MapMethod::patched;
    map_layers(b, o, &rb);
    int before = 0, after = 0;
    for (int k = 0; k < a.layer_count(); ++k) {
        before += ra.inverted[static_cast<std::size_t>(k)];
        after += rb.inverted[static_cast<std::size_t>(k)];
        EXPECT_LE(rb.inverted[static_cast<std::size_t>(k)], ra.inverted[static_cast<std::size_t>(k)]) << k;
        // Layers without tangles are left as the background mapping placed them.
        if (ra.inverted[static_cast<std::size_t>(k)] == 0) {
            EXPECT_EQ(a.coordinates(k), b.coordinates(k)) << k;
        }
    }
    EXPECT_GT(before, 0);  // the rotor does tangle the paper's mapping ...
    EXPECT_EQ(after, 0);   // ... and the patches remove every tangle
}

TEST(Map, SameResultWhateverTheThreadCount) {
    for (const MapMethod m : {MapMethod::background, MapMethod::patched, MapMethod::harmonic}) {
        LayerStack a = make_stack("rotor88", 9), b = a;
        MapOptions o;
        o.method = m;
        map_layers(a, o);
        o.threads = 3;
        map_layers(b, o);
        for (int k = 0; k < a.layer_count(); ++k) EXPECT_EQ(a.coordinates(k), b.coordinates(k)) << k;
    }
}

TEST(Map, MapsFromAnotherLayer) {
    LayerStack st = make_stack("rotor88", 9);
    map_layers(st);
    // Unset the top layers and map them again from the middle layer.
    for (int k = 6; k < 9; ++k) st.layer(k).interior_set = false;
    MapOptions o;
    o.from_layer = 4;
    MapReport rep;
    map_layers(st, o, &rep);
    EXPECT_EQ(rep.mapped, (std::vector<int>{0, 0, 0, 0, 0, 0, 1, 1, 1}));
    for (int k = 0; k < 9; ++k) EXPECT_EQ(nodes_outside_domain(st, k), 0);
}

TEST(Map, RefusesBadStacks) {
    const LayerStack base = make_stack("rotor88", 5);
    {  // no source triangulation
        LayerStack st(base.endwalls(), {0.0, 1.0}, base.ni(), base.nj());
        EXPECT_THROW(map_layers(st), InvalidInputError);
    }
    {  // a periodic pair no longer one pitch apart on layer 2
        LayerStack st = base;
        for (const auto v : st.mesh().vertices())
            if (st.role(v) == VertexRole::periodic_upper) {
                st.set_point(2, v, st.point(2, v) + Vec2(1e-3, 0.0));
                break;
            }
        try {
            map_layers(st);
            FAIL() << "accepted inconsistent ribs";
        } catch (const InvalidInputError& e) {
            EXPECT_NE(std::string(e.what()).find("layer 2"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("inconsistent"), std::string::npos) << e.what();
        }
    }
    {  // a boundary vertex without a position on one layer
        LayerStack st = base;
        st.set_point(3, OpenMesh::VertexHandle(5), Vec2(std::nan(""), 0.0));
        EXPECT_THROW(map_layers(st), InvalidInputError);
    }
    {  // an unset layer to map from
        LayerStack st = base;
        MapOptions o;
        o.from_layer = 2;
        EXPECT_THROW(map_layers(st, o), InvalidInputError);
        o.from_layer = 7;
        EXPECT_THROW(map_layers(st, o), InvalidInputError);
    }
    EXPECT_THROW(map_method("elastic-ish"), InvalidInputError);
    for (const MapMethod m : {MapMethod::background, MapMethod::patched, MapMethod::harmonic})
        EXPECT_EQ(map_method(map_method_name(m)), m);
}

TEST(Map, BladeGenImportKeepsEveryNodeInsideItsLayer) {
    // meshes/bladegen-rotor88: rotor88 exported as BladeGen (millimetres, X axis, stale
    // Windows paths), read through the .inf importer.
    SourceOptions so;
    so.layers = 26;
    const LayerStack base =
        build_source(BladeSurface(read_blade(std::string(TURBO_MESHES_DIR) + "/bladegen-rotor88/BladeGen.inf")), so);
    for (const MapMethod m : {MapMethod::background, MapMethod::patched}) {
        LayerStack st = base;
        MapOptions o;
        o.method = m;
        MapReport rep;
        map_layers(st, o, &rep);
        for (int k = 0; k < st.layer_count(); ++k)
            EXPECT_EQ(rep.outside[static_cast<std::size_t>(k)], 0) << map_method_name(m) << " layer " << k;
    }
}

// stack_quality's statistics are those of every triangle taken one by one (its angles skip the
// atan2 of angles that cannot be extremes; its percentile is a selection, not a sort): exactly,
// on layers mapped from the paper's hub source, tangled ones included.
TEST(Quality, StackStatisticsAreThoseOfEveryTriangle) {
    LayerStack st = rotor_stack();
    MapOptions o;
    o.method = MapMethod::background;
    map_layers(st, o);
    int inverted = 0;
    for (const LayerQuality& q : stack_quality(st, 2)) {
        ASSERT_TRUE(q.set);
        double min_angle = 180.0, max_angle = 0.0, sum = 0.0;
        std::vector<double> taus;
        for (const auto f : st.mesh().faces()) {
            const auto c = face_corners(st, q.layer, f);
            for (double a : angles_deg(c[0], c[1], c[2])) {
                min_angle = std::min(min_angle, a);
                max_angle = std::max(max_angle, a);
            }
            taus.push_back(tau(c[0], c[1], c[2]));
            sum += taus.back();
        }
        std::sort(taus.begin(), taus.end());
        EXPECT_EQ(q.min_angle, min_angle) << "layer " << q.layer;
        EXPECT_EQ(q.max_angle, max_angle) << "layer " << q.layer;
        EXPECT_EQ(q.min_tau, taus.front());
        EXPECT_EQ(q.p1_tau, taus[static_cast<std::size_t>(0.01 * static_cast<double>(taus.size() - 1))]);
        EXPECT_NEAR(q.mean_tau, sum / static_cast<double>(taus.size()), 1e-15);
        inverted += q.inverted;
    }
    EXPECT_GT(inverted, 0);  // the tangled layers were in it
}
