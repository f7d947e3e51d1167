#include "turbo/blade_surface.h"
#include "turbo/error.h"
#include "turbo/layer_surface.h"
#include "turbo/ogrid.h"
#include "turbo/preset.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

using namespace turbo;

namespace {
double chord_of(const LayerSection& s) {
    const Vec2 le = s.leading_edge(), te = s.trailing_edge();
    return (te - le).norm() * s.surface.scale(0.5 * (le.x() + te.x()));
}
}  // namespace

TEST(OGrid, ValidOnEveryPresetAt101Layers) {
    for (const std::string& name : preset_names()) {
        const BladeSurface blade(generate_blade(preset(name)));
        const std::vector<double> spans = layer_spans(101);
        for (std::size_t k = 0; k < spans.size(); ++k) {
            const LayerSection sec = blade.section(spans[k]);
            const OGridBlock g = build_ogrid(sec, chord_of(sec), OGridOptions{}, static_cast<int>(k));
            const OGridQuality q = ogrid_quality(g);
            EXPECT_EQ(q.invalid_quads, 0) << name << " layer " << k;
            EXPECT_GT(q.min_jacobian_ratio, 0.05) << name << " layer " << k;
            EXPECT_GT(q.min_angle, 10.0) << name << " layer " << k;
            EXPECT_LT(q.max_angle, 170.0) << name << " layer " << k;
            // Leading and trailing edges at fixed indices on every layer.
            EXPECT_EQ(g.at(0, 0), sec.leading_edge());
            EXPECT_EQ(g.at(g.ni / 2, 0), sec.trailing_edge());
        }
    }
}

TEST(OGrid, FirstCellHeightAndGrowth) {
    const BladeSurface blade(generate_blade(preset("rotor88")));
    const LayerSection sec = blade.section(0.5);
    OGridOptions o;
    o.first_cell = 0.001;
    o.first_cell_absolute = true;  // 1 mm
    o.growth = 1.1;
    const OGridBlock g = build_ogrid(sec, chord_of(sec), o, 0);
    const double r = sec.surface.scale(g.at(30, 0).x());
    // On the pressure side's flat part the wall-normal spacing is the requested height.
    const double h0 = (g.at(30, 1) - g.at(30, 0)).norm() * r;
    const double h1 = (g.at(30, 2) - g.at(30, 1)).norm() * r;
    EXPECT_NEAR(h0, 0.001, 5e-5);
    EXPECT_NEAR(h1 / h0, 1.1, 0.02);
}

TEST(OGrid, ClustersAtTheEdges) {
    const BladeSurface blade(generate_blade(preset("rotor88")));
    const LayerSection sec = blade.section(0.0);
    const OGridBlock g = build_ogrid(sec, chord_of(sec), OGridOptions{}, 0);
    const double le = (g.at(1, 0) - g.at(0, 0)).norm();
    const double mid = (g.at(g.ni / 4 + 1, 0) - g.at(g.ni / 4, 0)).norm();
    const double te = (g.at(g.ni / 2 + 1, 0) - g.at(g.ni / 2, 0)).norm();
    EXPECT_LT(le, 0.7 * mid);
    EXPECT_LT(te, 0.7 * mid);
}

TEST(OGrid, RejectsBadOptions) {
    const BladeSurface blade(generate_blade(preset("cascade")));
    const LayerSection sec = blade.section(0.0);
    OGridOptions o;
    o.ni = 15;
    EXPECT_THROW(build_ogrid(sec, 0.12, o, 0), InvalidInputError);
    o = {};
    o.nj = 1;
    EXPECT_THROW(build_ogrid(sec, 0.12, o, 0), InvalidInputError);
    o = {};
    o.growth = 0.5;
    EXPECT_THROW(build_ogrid(sec, 0.12, o, 0), InvalidInputError);
    o = {};
    o.first_cell = -1;
    EXPECT_THROW(build_ogrid(sec, 0.12, o, 0), InvalidInputError);
}

// Thin sections (2 .. 3 % thick) whose trailing-edge circle is smaller than the wall spacing
// (stress run seeds 69, 169, 180, 198): at the defaults every layer's O-grid is valid, and
// within the quad limits once the wall is resolved (WallSpacing::automatic picks it).
TEST(OGrid, ValidAtSharpTrailingEdgesOfRandomBlades) {
    for (std::uint64_t seed : {69u, 169u, 180u, 198u}) {
        const RandomBlade rb = random_blade(seed);
        const BladeSurface blade(generate_blade(rb.design));
        const std::vector<double> spans = layer_spans(rb.layers);
        for (std::size_t k = 0; k < spans.size(); ++k) {
            const LayerSection sec = blade.section(spans[k]);
            OGridBlock g;
            ASSERT_NO_THROW(g = build_ogrid(sec, chord_of(sec), OGridOptions{}, static_cast<int>(k)))
                << "seed " << seed << " layer " << k;
            // The block as returned, measured independently of the marching's own check.
            const OGridQuality q = ogrid_quality(g);
            EXPECT_EQ(q.invalid_quads, 0) << "seed " << seed << " layer " << k;
            EXPECT_TRUE(ogrid_meets_limits(q))
                << "seed " << seed << " layer " << k << ": Jacobian ratio " << q.min_jacobian_ratio << ", angles "
                << q.min_angle << " .. " << q.max_angle;
        }
    }
}

namespace {
// The wall-resolved settings users run: 200 x 40 nodes, a first cell of 2e-5 chord, growth 1.15.
OGridOptions wall_resolved() {
    OGridOptions o;
    o.ni = 200;
    o.nj = 40;
    o.first_cell = 2e-5;
    o.growth = 1.15;
    o.tuning.wall = WallSpacing::resolved;
    return o;
}
}  // namespace

// At y+ ~ 1 the first row is one first cell off the wall at every node (to the rounding of
// coordinates a million times larger), and every quad of every layer stays within the limits
// (Jacobian ratio >= 0.2, angles 20 .. 160) on the presets and the thin random blades whose
// trailing-edge circles are smaller than the wall spacing (seeds 69, 169, 180, 198).
TEST(OGrid, WallResolvedRowsKeepTheFirstCellAndTheQuadLimits) {
    std::vector<std::pair<std::string, Blade>> blades;
    for (const std::string& name : preset_names()) blades.emplace_back(name, generate_blade(preset(name)));
    for (std::uint64_t seed : {69u, 169u, 180u, 198u})
        blades.emplace_back("seed " + std::to_string(seed), generate_blade(random_blade(seed).design));
    const OGridOptions o = wall_resolved();
    for (const auto& [name, definition] : blades) {
        const BladeSurface blade(definition);
        std::vector<LayerSection> sections;
        for (double span : layer_spans(81, 2e-4)) sections.push_back(blade.section(span));  // issue 34's setting
        std::vector<const LayerSection*> all;
        for (const LayerSection& sec : sections) all.push_back(&sec);
        const std::vector<double> u = ogrid_wall_parameters(all, o);
        for (std::size_t k = 0; k < sections.size(); ++k) {
            const LayerSection& sec = sections[k];
            const std::vector<Vec2> wall = ogrid_wall(sec, u);
            const double h1 = 2e-5 * chord_of(sec);
            const OGridBlock g =
                build_ogrid(sec, wall, plan_ogrid_heights(h1, o, 1e300, median_wall_spacing(sec, wall), "test"), o,
                            static_cast<int>(k));
            const OGridQuality q = ogrid_quality(g);
            EXPECT_TRUE(ogrid_meets_limits(q)) << name << " layer " << k << ": Jacobian ratio " << q.min_jacobian_ratio
                                               << ", angles " << q.min_angle << " .. " << q.max_angle;
            for (int i = 0; i < g.ni; ++i) {
                const double h = (g.at(i, 1) - g.at(i, 0)).norm() * sec.surface.scale(g.at(i, 0).x());
                ASSERT_NEAR(h / h1, 1.0, 1e-6) << name << " layer " << k << " node " << i;
            }
        }
    }
}

// The resolved wall: neighbouring spacings within tuning.wall_ratio (and a little for the
// discrete steps), the same parameters on every layer so a node's place moves with the blade.
TEST(OGrid, ResolvedWallIsGradedAndSharedByTheLayers) {
    const BladeSurface blade(generate_blade(random_blade(180).design));
    const LayerSection a = blade.section(0.0), b = blade.section(1e-6);
    OGridOptions o = wall_resolved();
    const std::vector<double> u = ogrid_wall_parameters({&a, &b}, o);
    ASSERT_EQ(static_cast<int>(u.size()), o.ni);
    EXPECT_EQ(u[0], 0.0);
    EXPECT_EQ(u[static_cast<std::size_t>(o.ni / 2)], 1.0);
    const std::vector<Vec2> wa = ogrid_wall(a, u), wb = ogrid_wall(b, u);
    double ratio = 1.0, shift = 0.0;
    for (std::size_t i = 0; i < wa.size(); ++i) {
        const std::size_t n = (i + 1) % wa.size(), p = (i + wa.size() - 1) % wa.size();
        const double s1 = (wa[n] - wa[i]).norm(), s0 = (wa[i] - wa[p]).norm();
        ratio = std::max(ratio, std::max(s1 / s0, s0 / s1));
        shift = std::max(shift, (wa[i] - wb[i]).norm());
    }
    EXPECT_LT(ratio, o.tuning.wall_ratio + 0.06);
    EXPECT_LT(shift, 1e-5);  // the section itself moves by about 4e-7 per 1e-6 of span
    EXPECT_LE(wall_turn(wa), 90.0);
}

// Rows that would be thicker than the room are grown less from the first third on; uniform
// rows that do not fit are an error; nj = 0 picks the rows that reach the outer size.
TEST(OGrid, HeightsAreHeldToTheRoom) {
    OGridOptions o;
    o.nj = 31;
    o.growth = 1.2;
    const OGridHeights free = plan_ogrid_heights(1e-4, o, 1e300, 1e300, "test");
    EXPECT_FALSE(free.capped);
    EXPECT_NEAR(free.h.back() / free.h.front(), std::pow(1.2, 29), 1e-9);
    const OGridHeights held = plan_ogrid_heights(1e-4, o, 0.01, 1e300, "test");
    EXPECT_TRUE(held.capped);
    EXPECT_LE(held.thickness(), 0.01);
    EXPECT_GT(held.thickness(), 0.0099);
    EXPECT_EQ(held.h.front(), 1e-4);
    EXPECT_LT(held.outer_growth, 1.2);
    for (int j = 1; j < held.outer_from; ++j) EXPECT_NEAR(held.h[j] / held.h[j - 1], 1.2, 1e-12);
    EXPECT_THROW(plan_ogrid_heights(1e-3, o, 0.02, 1e300, "test"), MeshingError);  // 30 x 1e-3 > 0.02
    o.nj = 0;
    const OGridHeights rows = plan_ogrid_heights(1e-6, o, 1e300, 1e-2, "test");
    EXPECT_GE(rows.h.back(), 0.5 * o.tuning.outer_size * 1e-2);
    EXPECT_LT(rows.h[rows.h.size() - 2], 0.5 * o.tuning.outer_size * 1e-2);
}

// The flat-plate estimate: Cf = (2 log10 Re - 0.65)^-2.3 = 0.003745 at Re 1e6, so y+ 1 is
// 2.311e-5 of the chord; linear in y+.
TEST(OGrid, YPlusFirstCell) {
    double cf = 0.0;
    EXPECT_NEAR(yplus_first_cell(1.0, 1e6, &cf), 2.3108e-5, 1e-8);
    EXPECT_NEAR(cf, 0.0037455, 1e-7);
    EXPECT_DOUBLE_EQ(yplus_first_cell(30.0, 1e6), 30.0 * yplus_first_cell(1.0, 1e6));
    OGridOptions o;
    o.yplus = 1.0;  // without reynolds
    EXPECT_THROW(validate(o), InvalidOptionError);
    o.reynolds = 1e6;
    EXPECT_NO_THROW(validate(o));
}
