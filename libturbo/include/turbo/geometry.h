#pragma once
/// \file geometry.h
/// \brief Small planar geometry helpers shared by the blade and layer modules.

#include <Eigen/Core>

#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

namespace turbo {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

/// \brief z component of the cross product of two planar vectors.
inline double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// \brief Signed area of a closed polygon (positive when counter-clockwise). The closing edge
/// from the last point to the first is implied.
double signed_area(const std::vector<Vec2>& polygon);

/// \brief Area centroid of a closed polygon with non-zero area.
Vec2 polygon_centroid(const std::vector<Vec2>& polygon);

/// \brief Per vertex of a closed polyline, half the sum of the lengths of its two edges (the
/// local spacing of a ring of nodes: the O-grid's outer ring sets the triangles' size from it).
std::vector<double> ring_spacing(const std::vector<Vec2>& ring);

/// \brief Euclidean distance from \p p to the closed segment [\p a, \p b].
double point_segment_distance(const Vec2& p, const Vec2& a, const Vec2& b);

/// \brief Distance from \p p to the nearer of the open polyline \p line and its copy shifted by
/// (0, \p period) (a periodic boundary and its image); infinite for fewer than two points. The
/// least point_segment_distance over both copies' segments, to rounding (the comparisons are
/// made squared); fast where the line advances in x, as a passage's periodic rib does.
double periodic_polyline_distance(const Vec2& p, const std::vector<Vec2>& line, double period);

/// \brief Whether the closed segments [a, b] and [c, d] share a point (touching counts).
bool segments_intersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d);

/// \brief The first pair of non-adjacent edges of the closed polygon that intersect, or none.
/// Edge i joins point i to point (i + 1) mod n. Runs a sweep over the edges' x extents, so it is
/// fast for the thousands of points of a real blade section.
std::optional<std::pair<std::size_t, std::size_t>> find_self_intersection(const std::vector<Vec2>& polygon);

/// \brief Whether \p p lies inside the closed polygon (even-odd rule; points on the boundary
/// may go either way).
bool point_in_polygon(const Vec2& p, const std::vector<Vec2>& polygon);

/// \brief point_in_polygon for many queries against one polygon: the edges are binned into
/// horizontal bands, so a query tests only the edges that span its y. Same answers as
/// point_in_polygon (the same crossing rule per edge).
class PolygonQuery {
public:
    explicit PolygonQuery(std::vector<Vec2> polygon);
    bool inside(const Vec2& p) const;

private:
    std::vector<Vec2> poly_;
    double y0_ = 0.0, dy_ = 1.0;
    std::vector<std::vector<std::size_t>> bands_;  // edge i joins point i to point i - 1
};

/// \brief Whether two closed polygons share a point: their edges cross or touch, or one lies
/// inside the other.
bool polygons_overlap(const std::vector<Vec2>& a, const std::vector<Vec2>& b);

/// \brief Whether the open polyline \p open crosses or touches the closed polygon's edges.
bool polyline_crosses(const std::vector<Vec2>& open, const std::vector<Vec2>& polygon);

/// \brief Indices (i, j), i < j, of the two points farthest apart (the polygon's diameter).
std::pair<std::size_t, std::size_t> farthest_pair(const std::vector<Vec2>& points);

}  // namespace turbo
