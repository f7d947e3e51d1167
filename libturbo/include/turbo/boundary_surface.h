#pragma once
/// \file boundary_surface.h
/// \brief The closed triangulated boundary of a passage: exactly the boundary faces of its
/// hybrid mesh (hub and shroud layers, blade wall, inlet, outlet, both periodic surfaces), every
/// quad split into two triangles, the periodic surfaces matching node for node and face for
/// face. The input of a tetrahedral mesher (turbo/tet.h) for the same passage as ours.

#include "turbo/volume_mesh.h"

#include <array>
#include <string>
#include <vector>

namespace turbo {

/// \brief A closed, outward-oriented triangle surface with its patches and periodic pairs.
struct BoundarySurface {
    MachineKind kind = MachineKind::annular;
    double period = 0.0;  ///< as VolumeMesh::period
    std::vector<Vec3> nodes;
    std::vector<NodeId> volume_node;                  ///< each node's id in the volume mesh it came from (ascending)
    std::vector<std::array<NodeId, 3>> triangles;     ///< right-hand normal out of the passage
    std::vector<Patch> patch;                         ///< each triangle's patch
    std::vector<std::pair<NodeId, NodeId>> periodic;  ///< (lower, upper) surface node pairs, ascending by lower
    /// \brief The periodic map (lower to upper) applied to \p p.
    Vec3 periodic_image(const Vec3& p) const;
};

/// \brief The boundary of \p mesh (a hybrid or tetrahedral volume mesh of a passage). Nodes keep
/// the volume mesh's order. A quad is split along its shorter diagonal (ties: the one through
/// its smallest node); a quad of periodic_upper is measured and ranked through its periodic
/// partners on periodic_lower, so both periodic surfaces are split alike.
/// \throw InvalidInputError if a periodic_upper node has no partner.
BoundarySurface boundary_surface(const VolumeMesh& mesh);

/// \brief What check_surface found.
struct SurfaceCheck {
    std::size_t triangles = 0, edges = 0;
    std::size_t open_edges = 0;         ///< edges in one triangle only
    std::size_t nonmanifold_edges = 0;  ///< edges in more than two triangles
    std::size_t misoriented_edges = 0;  ///< edges two triangles run the same way (inconsistent orientation)
    std::size_t degenerate = 0;         ///< triangles with a repeated node or zero area
    double enclosed_volume = 0.0;       ///< by the divergence theorem: > 0 if the normals point out
    std::size_t periodic_unmatched =
        0;  ///< periodic_lower triangles whose image is no periodic_upper triangle (and vice versa)
    double max_periodic_error = 0.0;  ///< max |image(lower) - upper| / the bounding-box diagonal
    /// \brief Closed, manifold, consistently and outward oriented, periodic faces matched.
    bool valid() const {
        return open_edges == 0 && nonmanifold_edges == 0 && misoriented_edges == 0 && degenerate == 0 &&
               enclosed_volume > 0.0 && periodic_unmatched == 0 && max_periodic_error <= 1e-12;
    }
    /// \brief One line saying what is wrong (empty if valid).
    std::string describe() const;
};

/// \brief Checks that \p s is a closed two-manifold, consistently oriented with outward normals,
/// and that its periodic_lower faces map onto its periodic_upper faces.
/// \throw InvalidInputError if a triangle or periodic pair names a node that does not exist, or a
/// triangle has no patch.
SurfaceCheck check_surface(const BoundarySurface& s);

}  // namespace turbo
