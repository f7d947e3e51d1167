#pragma once
/// \file blade_surface.h
/// \brief The blade surface between the input sections, and the blade section on any layer.
///
/// Each input section is oriented counter-clockwise in its layer's (m', theta) plane, its
/// leading and trailing edges found as the two points farthest apart (the leading edge is the
/// upstream one), and it is parametrised by u: normalised arc length from the leading edge to
/// the trailing edge along the first side (u in [0, 1]) and back along the second (u in [1, 2]).
/// Points of equal u on different sections correspond. For each u the meridional parameter t,
/// the span s and the angle theta of the sections are interpolated in the section index by a
/// natural cubic spline (linear beyond the end sections), and the section on a layer at span s
/// is where that spanwise curve crosses the layer. On a layer through an input section that
/// lies on a layer surface, the input section is reproduced exactly.

#include "turbo/blade.h"
#include "turbo/layer_surface.h"

#include <vector>

namespace turbo {

/// \brief The blade section on one layer, in that layer's 2-D coordinates.
struct LayerSection {
    LayerSurface surface;
    std::vector<double> u;     ///< ascending parameters in [0, 2); u = 0 leading edge, 1 trailing
    std::vector<Vec2> points;  ///< #u by 2 list of (m', theta), a closed counter-clockwise loop

    /// \brief The point at parameter u (taken modulo 2), linear between the stored points.
    Vec2 at(double u) const;
    Vec2 leading_edge() const { return points.front(); }
    Vec2 trailing_edge() const;
};

/// \brief Options of the blade surface.
struct BladeSurfaceOptions {
    /// How far (span fraction) the surface may be extrapolated beyond the lowest and highest
    /// sections to reach the endwalls; farther is an error.
    double max_extrapolation = 0.05;
};

/// \brief The blade surface of a validated blade.
class BladeSurface {
public:
    /// \brief Analyses and validates the blade.
    /// \throw InvalidInputError naming the file, line and section for: fewer than 8 points,
    /// repeated points, an open or self-intersecting section, sections out of span order or
    /// crossing each other, sections that do not reach within max_extrapolation of the
    /// endwalls, points on the axis; and whatever MeridionalMap throws.
    explicit BladeSurface(const Blade& blade, const BladeSurfaceOptions& options = {});

    const Blade& blade() const { return blade_; }
    const MeridionalMap& meridional() const { return map_; }
    /// \brief Mean span fraction of each input section, ascending.
    const std::vector<double>& section_spans() const { return spans_; }
    /// \brief Parameter u of every point of input section k, in the order of
    /// blade().sections[k].points.
    const std::vector<double>& section_parameters(std::size_t k) const { return input_u_[k]; }

    LayerSurface layer(double span) const { return LayerSurface(map_, span); }
    /// \brief The blade section on the layer at span fraction \p span.
    /// \throw MeshingError if the spanwise curves do not cross the layer (folded surface).
    LayerSection section(double span) const;

private:
    struct Station;  // one input section resampled at the common parameters
    double solve_sigma(std::size_t i, double span) const;

    Blade blade_;
    MeridionalMap map_;
    std::vector<double> spans_;  // knots: mean span of each section
    std::vector<std::vector<double>> input_u_;
    std::vector<double> u_;                           // union of the sections' parameters
    std::vector<std::vector<double>> t_, s_, theta_;  // [section][u index]
    std::vector<std::vector<double>> second_;         // natural-spline operator: knots values -> M
    bool flat_ = true;                                // every section lies on its layer surface
};

/// \brief Checks every field of \p options that has a range.
/// \throw InvalidOptionError naming the first field out of range.
void validate(const BladeSurfaceOptions& options);

}  // namespace turbo
