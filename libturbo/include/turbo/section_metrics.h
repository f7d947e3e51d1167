#pragma once
/// \file section_metrics.h
/// \brief Measured properties of a blade section on a layer: what `turbo-blade --info` prints.

#include "turbo/blade_surface.h"

namespace turbo {

/// \brief Properties measured from a section's geometry. Angles in degrees from the meridional
/// direction (positive toward +theta), lengths in metres on the layer surface.
struct SectionMetrics {
    double span = 0.0;                ///< span fraction of the layer
    double r_min = 0.0, r_max = 0.0;  ///< radius range (annular) or z of the plane (cascade)
    double chord = 0.0;               ///< leading edge to trailing edge, along the surface
    double axial_chord = 0.0;         ///< extent along the axis (z; x for cascades)
    double stagger = 0.0;             ///< angle of the chord line
    double inlet_angle = 0.0;         ///< camber-line angle at the leading edge
    double exit_angle = 0.0;          ///< camber-line angle at the trailing edge
    double camber = 0.0;              ///< inlet_angle - exit_angle
    double max_thickness = 0.0;       ///< diameter of the largest inscribed circle
};

/// \brief The camber line: centres of the circles inscribed between the two sides, from near
/// the leading edge to near the trailing edge, in the layer's (m', theta), with the circles'
/// radii (same units). The leading and trailing edges themselves are not included.
struct CamberLine {
    std::vector<Vec2> points;
    std::vector<double> radii;
};
CamberLine camber_line(const LayerSection& section, int samples = 200);

/// \brief Measures a section. The camber line is the locus of centres of circles inscribed
/// between the two sides; its angles are those of the circular arc fitted to it, taken at the
/// points nearest the leading and trailing edges (exact for circular-arc camber lines).
/// Lengths in the blade-to-blade plane are measured in the plane developed at the section's
/// centroid radius.
SectionMetrics measure_section(const LayerSection& section);

}  // namespace turbo
