#pragma once
/// \file layer_surface.h
/// \brief The spanwise layer surfaces of a passage and their conformal 2-D coordinates.
///
/// Annular rows: the meridional plane (z, r) is parametrised by (t, s): t in [0, 1] is the
/// normalised arc length along the hub and shroud curves (matched points), s in [0, 1] the span
/// fraction, and the point is (1 - s) * hub(t) + s * shroud(t) (straight lines between matched
/// points). The layer at span s is the surface of revolution of the meridional polyline
/// s = const; its 2-D coordinates are (m', theta) with m' = integral of dm / r from t = 0. The
/// map is conformal: angles in (m', theta) are angles on the surface, lengths are r times.
///
/// Linear cascades: the layer at span s is the plane z = (1 - s) z_hub + s z_shroud with 2-D
/// coordinates (x, y); lengths are 1:1.

#include "turbo/blade.h"

#include <vector>

namespace turbo {

/// \brief The map between the meridional plane and (t, s), built from a blade's endwalls.
class MeridionalMap {
public:
    /// \throw InvalidInputError if the endwalls are missing, degenerate or cross each other.
    explicit MeridionalMap(const Blade& blade);

    MachineKind kind() const { return kind_; }
    /// \brief 2*pi/N (annular) or the pitch (cascade).
    double period() const { return period_; }

    /// \brief (t, s) of a meridional point: (z, r) for annular rows, (x, z) for cascades.
    /// Points beyond the ends of the curves extrapolate the end segments.
    Vec2 to_ts(const Vec2& meridional) const;
    /// \brief The meridional point of (t, s); inverse of to_ts.
    Vec2 point(double t, double s) const;

    /// \brief Breakpoints in t where the hub or the shroud polyline has a vertex, ascending,
    /// including 0 and 1 (annular only; {0, 1} for cascades).
    const std::vector<double>& breakpoints() const { return t_; }

private:
    MachineKind kind_;
    double period_ = 0.0;
    std::vector<double> t_;                // merged breakpoints
    std::vector<Vec2> hub_, shroud_;       // the two curves evaluated at t_
    double z_hub_ = 0.0, z_shroud_ = 0.0;  // cascade
};

/// \brief One layer: the map between its 2-D coordinates q = (m', theta) (or (x, y)) and 3-D.
class LayerSurface {
public:
    /// \throw InvalidInputError if the layer reaches the axis (r <= 0).
    LayerSurface(const MeridionalMap& map, double span);

    double span() const { return span_; }
    MachineKind kind() const { return kind_; }
    /// \brief The periodic shift in the second coordinate: 2*pi/N or the pitch.
    double period() const { return period_; }

    /// \brief 3-D point of q = (m', theta) (annular) or (x, y) (cascade).
    Vec3 to_3d(const Vec2& q) const;
    /// \brief q of a 3-D point on this layer; theta in (-pi, pi], or unwrapped to lie within pi
    /// of \p theta_ref.
    Vec2 from_3d(const Vec3& p, double theta_ref = 0.0) const;

    /// \brief Length scale of the 2-D coordinates at m': r (annular) or 1 (cascade).
    double scale(double m) const;
    /// \brief The meridional point ((z, r) or (x, z)) at m'.
    Vec2 meridional_point(double m) const;
    /// \brief m' of meridional parameter t, and back.
    double m_of_t(double t) const;
    double t_of_m(double m) const;
    /// \brief m' where the layer crosses the axial position \p z (annular: z; cascade: x).
    /// \throw InvalidInputError if the layer does not reach \p z.
    double m_at_axial(double z) const;

private:
    struct Segment {
        double t0, t1;  // meridional parameter range
        Vec2 a, b;      // meridional end points
        double length;  // |b - a|
        double k;       // dr/dl
        double m0, m1;  // m' at a and b
    };
    const Segment& segment_of_t(double t) const;
    const Segment& segment_of_m(double m) const;
    static Vec2 along(const Segment& g, double l) { return g.a + (g.b - g.a) * (l / g.length); }

    MachineKind kind_;
    double span_;
    double period_;
    double z_ = 0.0;  // cascade plane
    std::vector<Segment> segments_;
};

/// \brief Span fractions of \p count layers, hub (0) and shroud (1) included.
/// \param cluster_first 0 for uniform spacing; otherwise the first spacing next to hub and
/// shroud as a fraction of span, growing geometrically toward mid-span.
/// \throw InvalidInputError for count < 2 or cluster_first outside (0, 1/(count-1)].
std::vector<double> layer_spans(int count, double cluster_first = 0.0);

/// \brief Whether no two neighbouring spans of \p spans (ascending, from 0 to 1) are closer
/// than the uniform spacing 1 / (count - 1): layers not clustered at an endwall.
bool evenly_spaced(const std::vector<double>& spans);

}  // namespace turbo
