#include "helpers.h"

#include "turbo/blade_io.h"
#include "turbo/blade_surface.h"
#include "turbo/error.h"
#include "turbo/preset.h"

#include <gtest/gtest.h>

#include <sstream>

using namespace turbo;
using namespace turbo::test;

namespace {

double chord_of(const std::vector<Vec3>& pts) {
    double c = 0;
    for (const Vec3& a : pts)
        for (const Vec3& b : pts) c = std::max(c, (a - b).norm());
    return c;
}

// Every input point, evaluated back from the surface at its own span and parameter.
void expect_reproduces_sections(const Blade& blade, double tolerance_of_chord) {
    const BladeSurface surface(blade);
    for (std::size_t k = 0; k < blade.sections.size(); ++k) {
        const auto& pts = blade.sections[k].points;
        const double chord = chord_of(pts);
        const LayerSection sec = surface.section(surface.section_spans()[k]);
        const auto& u = surface.section_parameters(k);
        double worst = 0;
        for (std::size_t j = 0; j < pts.size(); ++j) {
            const Vec3 p = sec.surface.to_3d(sec.at(u[j]));
            worst = std::max(worst, (p - pts[j]).norm());
        }
        EXPECT_LE(worst, tolerance_of_chord * chord) << blade.name << " section " << k + 1;
    }
}

// Every \p step-th point of each input section of an annular blade, evaluated back from the
// surface at its own span and parameter, to 1e-9.
void expect_passes_through_inputs(const Blade& blade, const BladeSurface& surface, std::size_t step) {
    const MeridionalMap& map = surface.meridional();
    for (std::size_t k = 0; k < blade.sections.size(); ++k) {
        const auto& u = surface.section_parameters(k);
        for (std::size_t j = 0; j < blade.sections[k].points.size(); j += step) {
            const Vec3& p = blade.sections[k].points[j];
            const double s = map.to_ts({p.z(), std::hypot(p.x(), p.y())}).y();
            const LayerSection sec = surface.section(s);
            EXPECT_LE((sec.surface.to_3d(sec.at(u[j])) - p).norm(), 1e-9) << "section " << k + 1 << " point " << j + 1;
        }
    }
}

}  // namespace

TEST(BladeSurface, ReproducesInputSectionsOfPresets) {
    for (const std::string& name : preset_names()) expect_reproduces_sections(generate_blade(preset(name)), 1e-9);
}

TEST(BladeSurface, ParametersStartAtLeadingEdge) {
    const BladeSurface s(generate_blade(preset("rotor88")));
    const LayerSection sec = s.section(0.35);
    EXPECT_EQ(sec.u.front(), 0.0);
    EXPECT_LT(sec.leading_edge().x(), sec.trailing_edge().x());
    // The leading and trailing edges are the farthest points (to the resolution of the loop).
    const auto [a, b] = farthest_pair(sec.points);
    const double d = (sec.points[a] - sec.points[b]).norm();
    EXPECT_NEAR((sec.trailing_edge() - sec.leading_edge()).norm(), d, 1e-3 * d);
    EXPECT_GT(signed_area(sec.points), 0.0);
}

TEST(BladeSurface, SectionsBetweenInputsAreSmooth) {
    // Midway between two sections the interpolated section lies between its neighbours.
    const BladeSurface s(generate_blade(preset("rotor88")));
    const LayerSection a = s.section(0.3), m = s.section(0.35), b = s.section(0.4);
    for (double u : {0.0, 0.3, 0.7, 1.0, 1.5}) {
        const Vec2 pa = a.at(u), pm = m.at(u), pb = b.at(u);
        EXPECT_LE(pm.y(), std::max(pa.y(), pb.y()) + 1e-3);
        EXPECT_GE(pm.y(), std::min(pa.y(), pb.y()) - 1e-3);
    }
}

TEST(BladeSurface, SectionsNotOnLayerSurfaces) {
    // Sections on cylinders between a conical hub and a cylindrical shroud: their points span
    // a range of span fractions. Each point is reproduced from its own span and parameter.
    TextBlade t;
    t.hub = {{-0.2, 1.0}, {0.2, 1.1}};
    t.shroud = {{-0.2, 1.6}, {0.2, 1.6}};
    for (double r : {1.05, 1.2, 1.35, 1.5, 1.6})
        t.sections.push_back(ellipse_section(r, 60, 0.05, 0.012, 0.8 * (r - 1.05)));
    std::istringstream in(t.str());
    const Blade blade = read_native_blade(in, "cones.blade");
    const BladeSurface surface(blade);
    expect_passes_through_inputs(blade, surface, 7);
    // The hub section (extrapolated a little below the first section) is a valid loop.
    const LayerSection hub = surface.section(0.0);
    EXPECT_GT(signed_area(hub.points), 0.0);
    EXPECT_FALSE(find_self_intersection(hub.points));
}

namespace {
// Sections cut on planes inclined to the axis (r rising by `tilt` per unit of z), mean radii
// from 1.0 to 1.5 every 0.125: with tilt 2 over a chord of about 0.1 each spans about 0.18 of radius, so
// neighbouring span ranges overlap.
TextBlade inclined_sections(double tilt) {
    TextBlade t;
    int k = 0;
    for (double r : {1.0, 1.125, 1.25, 1.375, 1.5}) {
        std::vector<Vec3> pts = ellipse_section(r, 60, 0.05, 0.01, 0.1 * k++);
        for (Vec3& p : pts) {
            const double th = std::atan2(p.y(), p.x()), rr = r + tilt * p.z();
            p = {rr * std::cos(th), rr * std::sin(th), p.z()};
        }
        t.sections.push_back(pts);
    }
    return t;
}
}  // namespace

TEST(BladeSurface, SectionsWithOverlappingSpanRangesAreLoftedInTheirOrder) {
    TextBlade t = inclined_sections(2.0);
    std::istringstream in(t.str());
    const Blade blade = read_native_blade(in, "inclined.blade");
    const BladeSurface surface(blade);
    const MeridionalMap& map = surface.meridional();
    // The span ranges overlap, as meant.
    auto range = [&](std::size_t k) {
        double lo = 1e9, hi = -1e9;
        for (const Vec3& p : blade.sections[k].points) {
            const double s = map.to_ts({p.z(), std::hypot(p.x(), p.y())}).y();
            lo = std::min(lo, s), hi = std::max(hi, s);
        }
        return std::make_pair(lo, hi);
    };
    for (std::size_t k = 1; k < blade.sections.size(); ++k) EXPECT_LT(range(k).first, range(k - 1).second);
    expect_passes_through_inputs(blade, surface, 5);
    for (double s : {0.0, 0.3, 0.5, 1.0}) {
        const LayerSection sec = surface.section(s);
        EXPECT_GT(signed_area(sec.points), 0.0) << s;
        EXPECT_FALSE(find_self_intersection(sec.points)) << s;
    }
}

TEST(BladeSurface, RefusesSectionsThatCrossIn3D) {
    // The third section tilted the other way, so that its leading edge dips below the second's.
    TextBlade t = inclined_sections(2.0);
    for (Vec3& p : t.sections[2]) {
        const double th = std::atan2(p.y(), p.x()), r = std::hypot(p.x(), p.y()) - 4.0 * p.z();
        p = {r * std::cos(th), r * std::sin(th), p.z()};
    }
    std::istringstream in(t.str());
    try {
        (void)read_native_blade(in, "crossing.blade");
        ADD_FAILURE() << "accepted sections that cross";
    } catch (const InvalidInputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("crossing.blade:"), std::string::npos) << m;
        EXPECT_NE(m.find("section 3 crosses section 2"), std::string::npos) << m;
        EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
}

TEST(BladeSurface, RefusesBladeOverlappingItsNeighbour) {
    TextBlade t = TextBlade::simple();
    t.machine = "annular 400";  // pitch 0.9 deg: the sections overlap their neighbours
    std::istringstream in(t.str());
    try {
        read_native_blade(in, "crowded.blade");
        ADD_FAILURE() << "accepted overlapping blades";
    } catch (const InvalidInputError& e) {
        EXPECT_NE(std::string(e.what()).find("neighbour"), std::string::npos) << e.what();
    }
}
