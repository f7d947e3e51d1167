#pragma once
/// \file tet.h
/// \brief The all-tetrahedral baseline: TetGen 1.5 (libtet) meshing the closed boundary
/// surface of the same passage as ours (turbo/boundary_surface.h), the surface kept as it is.
///
/// This is the separate library turbo::tet (target turbo_tet). TetGen is licensed under the
/// AGPL v3: turbo::turbo does not depend on it; programs linking turbo::tet (turbo-tet) are
/// bound by TetGen's licence.

#include "turbo/boundary_surface.h"
#include "turbo/volume_mesh.h"

#include <cstddef>
#include <string>
#include <vector>

namespace turbo {

/// \brief TetGen's settings (see tetgen_switches for the switch string they give).
struct TetOptions {
    bool quality = true;        ///< refine for quality (-q); off: only the boundary's tetrahedralization
    double radius_edge = 2.0;   ///< -q: the largest circumradius / shortest edge ratio (TetGen's default 2.0; > 1)
    double min_dihedral = 0.0;  ///< -q: the smallest dihedral angle sought, degrees (0: TetGen's default, none; < 70)
    double max_volume = 0.0;    ///< -a: the largest tetrahedron volume (0: no bound)
};

/// \brief The TetGen switch string of \p o: "pYzQ" + "q<ratio>/<dihedral>" + "a<volume>".
/// \throw InvalidInputError for an option out of range.
std::string tetgen_switches(const TetOptions& o);

/// \brief What a TetGen run did.
struct TetReport {
    std::string switches;                            ///< the switch string TetGen ran with
    std::size_t input_nodes = 0, steiner_nodes = 0;  ///< the surface's nodes, the interior nodes TetGen added
    std::size_t boundary_faces = 0;  ///< boundary faces in TetGen's output (= the surface's triangles, -Y)
    double peak_mb =
        0.0;  ///< TetGen's process's peak resident memory less what it shared with the caller at its start, MB
    double seconds = 0.0;  ///< wall time of the run (the surface handed to TetGen, TetGen, its mesh taken back)
};

/// \brief Tetrahedralizes the passage bounded by \p surface with TetGen, the surface preserved
/// (-Y: no Steiner node on it), so the mesh's first nodes are the surface's, in order, and its
/// boundary faces are the surface's triangles with their patches; the periodic pairs carry over.
/// Tetrahedra in volume_mesh.h's node order (orient(p0, p1, p2, p3) > 0), cell layer -1. TetGen runs
/// in a child process (fork): its printing goes to a temporary file (the caller's stdout is
/// untouched) and is quoted on failure, and neither its known double free on failure (TetGen
/// 1.5.0) nor any crash of it can take the caller down. Call it while no other thread of the
/// caller runs (fork copies only the calling thread: a lock another thread holds stays held).
/// \throw InvalidInputError if \p surface is not closed, manifold and outward (check_surface),
/// too large for TetGen's int indices, or an option is out of range.
/// \throw MeshingError naming TetGen's reason when it fails (a self-intersecting surface, close
/// facets, a too small feature, an internal error) or its output breaks the contract above.
VolumeMesh tetrahedralize(const BoundarySurface& surface, const TetOptions& options, TetReport* report = nullptr);

/// \brief One run of tetrahedralize_to_nodes.
struct TetRun {
    double max_volume = 0.0;
    std::size_t nodes = 0;
    double seconds = 0.0;  ///< wall time of the run
};

/// \brief tetrahedralize with the largest volume chosen so that the mesh has about
/// \p target_nodes nodes: interior nodes taken inversely proportional to the bound, refitted
/// from each run, until within \p tolerance (relative) or \p max_runs runs; the closest run's
/// mesh is returned. Every run goes to \p runs. If even without a bound (options.max_volume is
/// ignored) TetGen makes more nodes than the target, that mesh is returned.
VolumeMesh tetrahedralize_to_nodes(const BoundarySurface& surface, TetOptions options, std::size_t target_nodes,
                                   double tolerance = 0.03, int max_runs = 6, std::vector<TetRun>* runs = nullptr,
                                   TetReport* report = nullptr);

/// \brief Checks every field of \p options that has a range.
/// \throw InvalidOptionError naming the first field out of range.
void validate(const TetOptions& options);

}  // namespace turbo
