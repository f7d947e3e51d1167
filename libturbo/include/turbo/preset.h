#pragma once
/// \file preset.h
/// \brief The parametric blade generator and the bundled presets.
///
/// A section is built from a circular-arc camber line and a thickness distribution given by
/// inscribed circles centred on it: radius r_le at the leading-edge circle, rising smoothly to
/// half the maximum thickness and falling to r_te at the trailing-edge circle. The section is
/// the envelope of those circles, so the leading and trailing edges are true circular arcs of
/// the given radii, tangent to the sides. The section is then scaled and turned so that its
/// leading edge to trailing edge line (its two farthest points) has exactly the given chord and
/// stagger, and placed with its area centroid at axial position 0, theta (or y) 0. Parameters
/// vary in span as cubics with zero slope at hub and tip.

#include "turbo/blade.h"

#include <cstdint>
#include <string>
#include <vector>

namespace turbo {

/// \brief Section parameters at one span.
struct SectionDesign {
    double stagger_deg = 0.0;  ///< chord line from the axial direction, toward +theta
    double camber_deg = 0.0;   ///< total turning of the camber line
    double chord = 0.1;        ///< metres
    double thickness = 0.1;    ///< maximum thickness / chord
    double le_radius = 0.02;   ///< leading-edge radius / chord
    double te_radius = 0.01;   ///< trailing-edge radius / chord
};

/// \brief A parametric blade row.
struct BladeDesign {
    std::string name;
    MachineKind kind = MachineKind::annular;
    int blade_count = 50;                      ///< annular
    double pitch = 0.1;                        ///< cascade, metres
    std::vector<Vec2> hub, shroud;             ///< annular endwalls (z, r), metres
    double span_hub = 0.0, span_shroud = 0.1;  ///< cascade endwall planes z, metres
    SectionDesign at_hub, at_tip;
    int sections = 11;         ///< number of sections, uniform in span, hub and tip included
    int points_per_side = 90;  ///< points on each side between the edge circles
};

/// \brief The section parameters at span fraction \p s: cubic blend with zero end slopes.
SectionDesign design_at(const BladeDesign& design, double s);

/// \brief Builds the blade; the result passes BladeSurface validation.
/// \throw InvalidInputError for parameters that give no valid section (e.g. thickness so large
/// that the sides fold).
Blade generate_blade(const BladeDesign& design);

/// \brief Names of the bundled presets: "rotor88", "flared", "cascade".
std::vector<std::string> preset_names();

/// \brief The design of a bundled preset. \throw InvalidInputError for an unknown name.
BladeDesign preset(const std::string& name);

/// \brief A random blade row for stress runs, and the layer count to mesh it with.
///
/// Drawn from a fixed seed by a portable generator (splitmix64; the same seed gives the same
/// blade on every platform). The ranges, each uniform:
/// - kind: annular (85 %) or linear cascade (15 %);
/// - annular: 12 .. 80 blades, tip radius 1 m, hub / tip radius ratio 0.4 .. 0.9 at the blade,
///   hub and shroud straight lines whose radii change over the domain by up to +-40 % and
///   +-20 % of the annulus height; cascade: pitch 0.1 m, span 0.5 .. 3 pitches;
/// - solidity (chord / pitch at the section's radius) 0.6 .. 2.0 at hub and at tip;
/// - stagger variation hub to tip 0 .. 100 deg, either sign, about a mean stagger -25 .. 25 deg;
/// - camber 0 .. 120 deg at hub and at tip;
/// - maximum thickness 2 .. 25 % of the chord at hub and at tip; leading-edge radius 10 .. 20 %
///   and trailing-edge radius 5 .. 10 % of the thickness;
/// - layers 2 .. 101.
/// A draw that is no blade row is drawn again (counted in `redraws`): a camber line turning
/// upstream (|stagger| + camber / 2 > 75 deg at hub or tip: the method's periodic boundaries
/// follow the camber line), or neighbours closer than twice the thickness (pitch * cos(stagger)
/// < 2 * thickness * chord: the passage would be shut).
struct RandomBlade {
    BladeDesign design;
    int layers = 2;
    int redraws = 0;
    std::string summary;  ///< the drawn parameters, one line
};

/// \brief The random blade row of \p seed (see RandomBlade). \throw InvalidInputError if 1000
/// draws in a row give no blade row (not expected: about one draw in three is redrawn).
RandomBlade random_blade(std::uint64_t seed);

}  // namespace turbo
