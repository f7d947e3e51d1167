#include "turbo/blade_surface.h"
#include "turbo/error.h"
#include "turbo/layer_surface.h"
#include "turbo/ogrid.h"
#include "turbo/preset.h"

#include <gtest/gtest.h>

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

// Thin sections (2 .. 3 % thick) whose trailing-edge circle is smaller than the wall spacing:
// the node at the trailing edge (u = 1, not the circle's downstream tip) has neighbours at
// unequal distances and the chord's normal points back into the blade. These random blades'
// O-grids folded at quad i = 59 before the safe normals (stress run seeds 69, 169, 180, 198).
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
            // (Its quality at the trailing edge is poor, max angles up to 179 deg, as on
            // neighbouring layers that never folded: a 40 deg wedge met by one normal per node.)
            const OGridQuality q = ogrid_quality(g);
            EXPECT_EQ(q.invalid_quads, 0) << "seed " << seed << " layer " << k;
            EXPECT_GT(q.min_jacobian_ratio, 0.0) << "seed " << seed << " layer " << k;
        }
    }
}
