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

#include <string>
#include <vector>

namespace turbo {

/// \brief Section parameters at one span.
struct SectionDesign {
    double stagger_deg = 0.0;    ///< chord line from the axial direction, toward +theta
    double camber_deg = 0.0;     ///< total turning of the camber line
    double chord = 0.1;          ///< metres
    double thickness = 0.1;      ///< maximum thickness / chord
    double le_radius = 0.02;     ///< leading-edge radius / chord
    double te_radius = 0.01;     ///< trailing-edge radius / chord
};

/// \brief A parametric blade row.
struct BladeDesign {
    std::string name;
    MachineKind kind = MachineKind::annular;
    int blade_count = 50;        ///< annular
    double pitch = 0.1;          ///< cascade, metres
    std::vector<Vec2> hub, shroud;  ///< annular endwalls (z, r), metres
    double span_hub = 0.0, span_shroud = 0.1;  ///< cascade endwall planes z, metres
    SectionDesign at_hub, at_tip;
    int sections = 11;           ///< number of sections, uniform in span, hub and tip included
    int points_per_side = 90;    ///< points on each side between the edge circles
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

}  // namespace turbo
