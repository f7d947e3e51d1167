#pragma once
/// \file volume_mesh.h
/// \brief The 3-D mesh of a passage (VolumeMesh: nodes, cell blocks, boundary patches, periodic
/// node pairs), as extrude.h and tet.h build it and the writers (volume_io.h) take it, and its
/// exact validity certificate (check_volume, certify_volume).
///
/// Cell node order is the Gmsh / CGNS one: a prism (a, b, c, a', b', c') has its bottom
/// triangle (a, b, c) turning right-handed toward its top (a', b', c'), that is
/// orient(a, b, c, a') > 0 where orient(p, q, r, s) = det(q - p, r - p, s - p); a hexahedron
/// (p0 .. p3 bottom, p4 .. p7 top) likewise with orient(p0, p1, p3, p4) > 0; a tetrahedron
/// (p0, p1, p2, p3) with orient(p0, p1, p2, p3) > 0. Boundary faces are ordered so that their
/// right-hand normal points out of the passage.

#include "turbo/blade.h"
#include "turbo/geometry.h"

#include <Eigen/Geometry>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace turbo {

using NodeId = std::int64_t;

/// \brief The boundary patches, in the order every writer numbers them.
enum class Patch : int {
    hub = 0,     ///< layer 0
    shroud = 1,  ///< the last layer
    blade = 2,   ///< the O-grid's wall ring
    inlet = 3,
    outlet = 4,
    periodic_lower = 5,  ///< the lower periodic surface (smaller theta, or y)
    periodic_upper = 6,  ///< the upper one: periodic_lower rotated by 2*pi/N (shifted by the pitch)
};
constexpr int patch_count = 7;
/// \brief "hub", "shroud", "blade", "inlet", "outlet", "periodic_lower", "periodic_upper".
const char* patch_name(Patch p);
/// \brief The name of the volume in every format: "fluid".
inline const char* volume_name() { return "fluid"; }

/// \brief The periodic map of a passage applied to \p p: a rotation by \p period about z
/// (annular) or a shift by \p period in y (cascade).
Vec3 periodic_map(MachineKind kind, double period, const Vec3& p);

enum class CellType : int { tet = 4, prism = 6, hex = 8 };  ///< value = node count

/// \brief Cells of one type: node ids (nodes_per_cell each) and each cell's layer (the cell
/// lies between layers `layer` and `layer + 1`).
struct CellBlock {
    CellType type = CellType::prism;
    std::vector<NodeId> nodes;
    std::vector<int> layer;
    int nodes_per_cell() const { return static_cast<int>(type); }
    std::size_t size() const { return layer.size(); }
};

/// \brief Boundary faces of one patch: triangles and quadrilaterals, outward.
struct PatchFaces {
    std::vector<NodeId> triangles;  ///< 3 ids each
    std::vector<NodeId> quads;      ///< 4 ids each
    std::size_t size() const { return triangles.size() / 3 + quads.size() / 4; }
};

/// \brief A volume mesh of a passage. Nodes are numbered layer by layer: node
/// k * nodes_per_layer + v is vertex v of layer k, where v < n (the stack's vertex count) is the
/// stack's vertex v and v = n + i + ni * j the O-grid node (i, j) for j < nj - 1 (the ring,
/// j = nj - 1, is the stack's vertices 0 .. ni - 1). The tetrahedral split may add nodes after
/// the last layer's (cell centroids, see ExtrudeOptions::tets).
struct VolumeMesh {
    MachineKind kind = MachineKind::annular;
    double period = 0.0;  ///< 2*pi/N (rotation about z) or the pitch (shift in y)
    int layers = 0;
    NodeId nodes_per_layer = 0;
    std::vector<Vec3> nodes;
    std::vector<CellBlock> cells;  ///< hexahedra, prisms (or tetrahedra)
    std::array<PatchFaces, patch_count> patches;
    /// \brief (lower, upper) node pairs: upper = lower rotated by `period` about z (shifted by
    /// `period` in y), ascending by lower.
    std::vector<std::pair<NodeId, NodeId>> periodic;

    std::size_t cell_count() const;
    std::size_t face_count() const;  ///< boundary faces
    const PatchFaces& patch(Patch p) const { return patches[static_cast<std::size_t>(p)]; }
    /// \brief The periodic map applied to \p p (lower to upper).
    Vec3 periodic_image(const Vec3& p) const;
    /// \brief The 4 x 4 affine matrix of the periodic map (row major).
    std::array<double, 16> periodic_transform() const;
};

/// \brief The validity certificate of a volume mesh.
struct VolumeCheck {
    std::size_t cells = 0, invalid_cells = 0;
    std::size_t predicates = 0;  ///< exact tests evaluated
    // The first invalid cell (in block order): its block's type, index in the block, layer,
    // and the corner (node index within the cell) whose tetrahedron is not positive.
    CellType first_type = CellType::prism;
    std::size_t first_cell = 0;
    int first_layer = -1, first_corner = -1;  ///< corner: the node's index within the cell
    NodeId first_node = -1;                   ///< that corner's node id
    std::string first_what;                   ///< "corner" or "twisted side faces along the vertical edge"
    double max_periodic_error = 0.0;          ///< max |image(lower) - upper| / the nodes' bounding-box diagonal
    std::size_t periodic_pairs = 0;
    double min_volume = 0.0, max_volume = 0.0;  ///< signed cell volumes (floating point)
    bool valid() const { return invalid_cells == 0 && max_periodic_error <= 1e-12; }  // NaN: invalid
    /// \brief One line naming the first invalid cell, its layer and corner (empty if valid).
    std::string describe() const;
};

/// \brief Checks every cell exactly: the orientation of the tetrahedron at each corner (a node
/// and its three edge neighbours in the cell: the corner Jacobian) by CGAL's exact predicate;
/// for tetrahedra the tetrahedron itself. For prisms also the twist of the quad faces: the
/// Jacobian of the linear prism is linear across the triangle and quadratic along the span, so it
/// is positive everywhere iff it is positive along the three vertical edges, each a quadratic
/// decided exactly from its Bernstein coefficients (interval arithmetic, exact rationals where
/// that is uncertain). Hexahedra: the eight corners and the same test along their four vertical
/// edges (the trilinear Jacobian is bilinear across a layer, so this is necessary, not a proof
/// for the interior). Also the periodic pairs (relative to the passage's size).
VolumeCheck check_volume(const VolumeMesh& mesh, int threads = 1);

/// \brief check_volume, throwing MeshingError naming the first invalid cell, its layer and its
/// corner (or the worst periodic pair) if the mesh is not valid.
VolumeCheck certify_volume(const VolumeMesh& mesh, int threads = 1);

/// \brief The 3-D signed volume of cell \p c of \p block (sum of a decomposition into
/// tetrahedra; exact for planar faces).
double cell_volume(const VolumeMesh& mesh, const CellBlock& block, std::size_t c);

}  // namespace turbo
