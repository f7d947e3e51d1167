#pragma once
/// \file volume_stats.h
/// \brief Size and shape figures of a volume mesh, defined alike for tetrahedra, prisms and
/// hexahedra, for comparing meshes of the same passage (turbo-tet --compare).

#include "turbo/volume_mesh.h"

#include <cstddef>

namespace turbo {

/// \brief Figures of one volume mesh.
struct VolumeStats {
    std::size_t nodes = 0;
    std::size_t tets = 0, prisms = 0, hexes = 0;
    /// \brief Distinct faces (interior and boundary), triangles and quadrilaterals, counted as
    /// (faces of every cell + boundary faces) / 2, which holds for a conforming mesh.
    std::size_t triangle_faces = 0, quad_faces = 0, boundary_faces = 0;
    /// \brief Dihedral angles in degrees. At every corner of every cell (a node and its three
    /// edges in the cell) the three angles between the corner's faces along its edges: for a
    /// tetrahedron these are its six dihedral angles, for prisms and hexahedra with planar faces
    /// theirs, for warped faces the corner's. The extremes are the angles, atan2(|a x b|, a . b)
    /// of the two face normals, of the corners with the largest and the smallest cosine.
    double min_dihedral = 0.0, max_dihedral = 0.0;
    /// \brief The smallest corner scaled Jacobian: det(e1, e2, e3) / (|e1| |e2| |e3|) at each
    /// corner, times sqrt(2) for tetrahedra and 2 / sqrt(3) for prisms so that the regular cell
    /// scores 1 (Verdict's definitions; hexahedra at their corners). Negative: inverted.
    double min_scaled_jacobian = 0.0;
    /// \brief The wall-normal spacing at the blade: for each blade face, the mean distance from
    /// its plane to the nodes of its cell off the face (the first cell height: a tetrahedron's
    /// height over the face, a hexahedron's distance to its opposite face). Min, mean (over
    /// faces) and max; the blade's area.
    double wall_min = 0.0, wall_mean = 0.0, wall_max = 0.0, blade_area = 0.0;
    std::size_t wall_faces = 0;
    double volume = 0.0;     ///< sum of the cells' volumes
    double mean_edge = 0.0;  ///< mean length of the cells' edges (each cell's edges, shared ones counted per cell)
    std::size_t cells() const { return tets + prisms + hexes; }
};

/// \brief Computes the figures of \p mesh (cells in parallel chunks, merged in order).
/// \throw MeshingError if a blade face belongs to no cell.
VolumeStats volume_stats(const VolumeMesh& mesh, int threads = 1);

/// \brief Estimates of the tetrahedra an isotropic tetrahedral mesh of a passage of volume
/// \p volume needs to reach the wall spacing \p wall (the height of a regular tetrahedron at the
/// blade, whose area is \p wall_area).
struct TetEstimate {
    double uniform = 0.0;  ///< every tetrahedron of that height: volume / (regular tetrahedron's volume)
    /// \brief Sizes growing by \p growth per cell away from the wall up to the height \p far,
    /// then constant: wall_area * (1/wall^2 - 1/far^2) / (2 (growth - 1) v) over the graded
    /// layer (v the regular tetrahedron's volume over its height cubed), the rest of the volume
    /// at the size \p far.
    double graded = 0.0;
};
TetEstimate estimate_tets_for_wall_spacing(double volume, double wall_area, double wall, double far, double growth);

}  // namespace turbo
