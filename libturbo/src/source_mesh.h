#pragma once
// Internal: the constrained Delaunay triangulation with refinement of a planar domain with one
// hole. CGAL is confined to source_mesh.cpp.

#include "turbo/error.h"
#include "turbo/geometry.h"

#include <array>
#include <functional>
#include <vector>

namespace turbo::detail {

struct PlanarDomain {
    std::vector<Vec2> outer;  ///< closed counter-clockwise boundary polygon
    std::vector<Vec2> hole;   ///< closed polygon of the hole
    Vec2 hole_seed;           ///< a point inside the hole
    std::vector<Vec2> extra;  ///< interior points to insert before refinement
    /// Periodic pairing of outer segments: a point p on segment i (outer[i] to outer[i + 1]) has
    /// its image p + shift[i] on segment partner[i] (-1: unpaired). A point the refinement adds
    /// on a paired segment gets its image added too.
    std::vector<int> partner;
    std::vector<Vec2> shift;
};

struct PlanarMesh {
    /// The input points (outer, then hole, in order), then the extra points and the points the
    /// refinement added.
    std::vector<Vec2> points;
    std::vector<std::array<int, 3>> triangles;  ///< counter-clockwise
    /// For every point: the outer segment it was added on, or -1 (input points, interior).
    std::vector<int> segment;
};

/// Refines until every triangle has its minimum angle's squared sine >= \p aspect_bound (0.125:
/// about 20.7 degrees) and its longest edge below size(centroid). Outer segments may be split
/// (Ruppert), paired segments in pairs; the hole's segments must not be: if the refinement
/// would split one, the result of a refinement that splits no boundary segment is returned.
/// Above the 20.7 degree bound Ruppert's refinement need not end: past a point count no graded
/// mesh of the domain needs, or a long run of steps that add no point, it throws
/// RefinementStuck.
PlanarMesh triangulate(const PlanarDomain& domain, const std::function<double(const Vec2&)>& size, double aspect_bound);

/// \brief The refinement would not end (see triangulate).
class RefinementStuck : public MeshingError {
public:
    using MeshingError::MeshingError;
};

}  // namespace turbo::detail
