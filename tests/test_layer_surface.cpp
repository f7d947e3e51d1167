#include "turbo/error.h"
#include "turbo/layer_surface.h"

#include <gtest/gtest.h>

#include <random>

using namespace turbo;

namespace {

Blade endwalls(std::vector<Vec2> hub, std::vector<Vec2> shroud) {
    Blade b;
    b.blade_count = 30;
    b.hub = std::move(hub);
    b.shroud = std::move(shroud);
    b.source = "test";
    return b;
}

Blade cylinder() { return endwalls({{-0.5, 1.0}, {0.5, 1.0}}, {{-0.5, 2.0}, {0.5, 2.0}}); }
Blade cone() { return endwalls({{-0.5, 1.0}, {0.5, 1.3}}, {{-0.5, 2.0}, {0.5, 2.4}}); }
// Straight endwalls that would meet 13 % of the domain upstream of the inlet (a random blade
// row's: the inverse map once took the apex root there and returned spans of 1e17).
Blade converging() {
    return endwalls({{-0.184144, 0.98793}, {0.184144, 0.808987}}, {{-0.184144, 1.00844}, {0.184144, 0.991558}});
}
Blade flared() {
    std::vector<Vec2> shroud;
    for (int i = 0; i <= 30; ++i) {
        const double q = i / 30.0;
        shroud.push_back({-0.4 + 0.8 * q, 1.8 + 0.4 * q * q});
    }
    return endwalls({{-0.5, 1.0}, {0.0, 1.05}, {0.5, 1.2}}, shroud);
}

// (m', theta) -> 3-D -> (m', theta) and 3-D -> (m', theta) -> 3-D, relative to 1e-12.
void check_round_trips(const Blade& blade) {
    const MeridionalMap map(blade);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    for (double s : {0.0, 0.1, 0.37, 0.5, 0.9, 1.0}) {
        const LayerSurface layer(map, s);
        const double m0 = layer.m_of_t(0.0), m1 = layer.m_of_t(1.0);
        for (int i = 0; i < 200; ++i) {
            const Vec2 q(m0 + (m1 - m0) * uni(rng), -1.0 + 2.0 * uni(rng));
            const Vec3 p = layer.to_3d(q);
            const Vec2 back = layer.from_3d(p);
            EXPECT_NEAR(back.x(), q.x(), 1e-12 * std::max(1.0, std::abs(q.x())));
            EXPECT_NEAR(back.y(), q.y(), 1e-12);
            const Vec3 again = layer.to_3d(back);
            EXPECT_LE((again - p).norm(), 1e-12 * p.norm());
            // The point lies on the layer: its span fraction is s.
            const Vec2 ts = map.to_ts({p.z(), std::hypot(p.x(), p.y())});
            EXPECT_NEAR(ts.y(), s, 1e-12);
            EXPECT_NEAR(layer.t_of_m(q.x()), ts.x(), 1e-12);
        }
    }
}

// Conformality: a small step (dm, dtheta) has length r * |(dm, dtheta)| in every direction.
void check_conformal(const Blade& blade) {
    const MeridionalMap map(blade);
    for (double s : {0.0, 0.5, 1.0}) {
        const LayerSurface layer(map, s);
        const double m = 0.5 * (layer.m_of_t(0.2) + layer.m_of_t(0.8));
        const Vec2 q(m, 0.3);
        const double h = 1e-6;
        for (double a : {0.0, 0.7, 1.6, 2.5}) {
            const Vec2 d(std::cos(a), std::sin(a));
            const double len = (layer.to_3d(q + h * d) - layer.to_3d(q - h * d)).norm() / (2 * h);
            EXPECT_NEAR(len, layer.scale(m), 1e-6 * layer.scale(m));
        }
    }
}

}  // namespace

TEST(LayerSurface, CylinderIsZOverR) {
    const MeridionalMap map(cylinder());
    const LayerSurface layer(map, 0.25);
    EXPECT_DOUBLE_EQ(layer.scale(0.1), 1.25);
    const Vec3 p = layer.to_3d({0.4 / 1.25, 0.2});
    EXPECT_NEAR(p.z(), -0.1, 1e-15);  // m' = 0 at the curves' start z = -0.5
    EXPECT_NEAR(std::hypot(p.x(), p.y()), 1.25, 1e-15);
    EXPECT_NEAR(layer.m_at_axial(0.0), 0.5 / 1.25, 1e-15);
    EXPECT_NEAR(layer.period(), 2 * M_PI / 30, 1e-15);
}

TEST(LayerSurface, RoundTripCylinder) { check_round_trips(cylinder()); }
TEST(LayerSurface, RoundTripCone) { check_round_trips(cone()); }
TEST(LayerSurface, RoundTripFlared) { check_round_trips(flared()); }
TEST(LayerSurface, RoundTripConverging) { check_round_trips(converging()); }
TEST(LayerSurface, ConformalCylinder) { check_conformal(cylinder()); }
TEST(LayerSurface, ConformalCone) { check_conformal(cone()); }
TEST(LayerSurface, ConformalFlared) { check_conformal(flared()); }

TEST(LayerSurface, ConeMatchesClosedForm) {
    // On a cone r = r0 + k l the conformal coordinate is ln(r / r0) / k.
    const MeridionalMap map(cone());
    const LayerSurface layer(map, 0.0);
    const double L = std::hypot(1.0, 0.3), k = 0.3 / L;
    EXPECT_NEAR(layer.m_of_t(1.0), std::log(1.3) / k, 1e-14);
}

TEST(LayerSurface, ExtrapolatesBeyondCurveEnds) {
    const MeridionalMap map(cone());
    const LayerSurface layer(map, 0.5);
    const Vec2 q(layer.m_of_t(1.0) + 0.05, 0.1);
    EXPECT_NEAR((layer.from_3d(layer.to_3d(q)) - q).norm(), 0.0, 1e-13);
    const Vec2 q0(-0.05, 0.1);
    EXPECT_NEAR((layer.from_3d(layer.to_3d(q0)) - q0).norm(), 0.0, 1e-13);
}

TEST(LayerSurface, CascadeIsPlanar) {
    Blade b;
    b.kind = MachineKind::cascade;
    b.pitch = 0.1;
    b.span_hub = 0.0;
    b.span_shroud = 0.2;
    const MeridionalMap map(b);
    const LayerSurface layer(map, 0.5);
    const Vec3 p = layer.to_3d({0.3, -0.04});
    EXPECT_EQ(p, Vec3(0.3, -0.04, 0.1));
    EXPECT_EQ(layer.from_3d(p), Vec2(0.3, -0.04));
    EXPECT_EQ(layer.scale(0.3), 1.0);
    EXPECT_EQ(layer.period(), 0.1);
}

TEST(LayerSurface, RejectsBadEndwalls) {
    EXPECT_THROW(MeridionalMap(endwalls({{-0.5, 2.0}, {0.5, 2.0}}, {{-0.5, 1.0}, {0.5, 1.0}})),
                 InvalidInputError);  // hub above shroud
    EXPECT_THROW(MeridionalMap(endwalls({{-0.5, 1.0}, {0.5, 1.8}}, {{-0.5, 1.5}, {0.5, 1.5}})),
                 InvalidInputError);  // crossing
    EXPECT_THROW(MeridionalMap(endwalls({{-0.5, 1.0}}, {{-0.5, 1.5}, {0.5, 1.5}})),
                 InvalidInputError);  // one point
    EXPECT_THROW(MeridionalMap(endwalls({{-0.5, 0.0}, {0.5, 1.0}}, {{-0.5, 1.5}, {0.5, 1.5}})),
                 InvalidInputError);  // on the axis
    try {
        MeridionalMap(endwalls({{-0.5, 2.0}, {0.5, 2.0}}, {{-0.5, 1.0}, {0.5, 1.0}}));
    } catch (const InvalidInputError& e) {
        EXPECT_NE(std::string(e.what()).find("above the shroud"), std::string::npos) << e.what();
    }
}

TEST(LayerSurface, CurvesGivenOutletToInletAreReversed) {
    const MeridionalMap a(cone());
    const MeridionalMap b(endwalls({{0.5, 1.3}, {-0.5, 1.0}}, {{0.5, 2.4}, {-0.5, 2.0}}));
    EXPECT_EQ(a.point(0.3, 0.4), b.point(0.3, 0.4));
}

TEST(LayerSpans, Uniform) {
    const auto s = layer_spans(51);
    ASSERT_EQ(s.size(), 51u);
    EXPECT_EQ(s.front(), 0.0);
    EXPECT_EQ(s.back(), 1.0);
    for (int i = 0; i < 51; ++i) EXPECT_NEAR(s[i], i / 50.0, 1e-15);
}

TEST(LayerSpans, ClusteredGeometric) {
    for (int count : {10, 11, 51}) {
        const double first = 0.005;
        const auto s = layer_spans(count, first);
        ASSERT_EQ(static_cast<int>(s.size()), count);
        EXPECT_EQ(s.front(), 0.0);
        EXPECT_EQ(s.back(), 1.0);
        EXPECT_NEAR(s[1], first, 1e-12);
        EXPECT_NEAR(1.0 - s[count - 2], first, 1e-12);
        const double q = (s[2] - s[1]) / s[1];
        EXPECT_GT(q, 1.0);
        for (int i = 1; i + 1 < count / 2; ++i) EXPECT_NEAR((s[i + 1] - s[i]) / (s[i] - s[i - 1]), q, 1e-9);
        for (int i = 0; i < count; ++i) EXPECT_NEAR(s[i], 1.0 - s[count - 1 - i], 1e-12);
    }
}

TEST(LayerSpans, Rejects) {
    EXPECT_THROW(layer_spans(1), InvalidInputError);
    EXPECT_THROW(layer_spans(11, 0.2), InvalidInputError);
    EXPECT_THROW(layer_spans(11, -0.01), InvalidInputError);
}
