#pragma once
/// \file submesh.h
/// \brief The submesh of a node (the triangles sharing it, Kim & Cizmas 2002, "Mesh
/// Smoothing"): its boundary's type and the valid region of the common node, the kernel.

#include "turbo/geometry.h"

#include <vector>

namespace turbo {

/// \brief The type of a submesh boundary (the paper's Figs. 2 and 3).
enum class BoundaryType {
    convex,    ///< simple, counter-clockwise, every corner convex
    star,      ///< simple, counter-clockwise, at least one concave corner
    tangled,   ///< non-simple: two boundary edges cross
    inverted,  ///< simple but clockwise (negative area)
};

/// \brief "convex", "star", "tangled" or "inverted".
const char* boundary_type_name(BoundaryType t);

/// \brief The type of the closed boundary polygon \p ring (the submesh's outer nodes in the
/// order of its triangles, counter-clockwise for a valid submesh). Corners turning by less than
/// 1e-12 of the boundary's squared size count as convex.
BoundaryType classify_boundary(const std::vector<Vec2>& ring);

/// \brief The kernel of \p ring: the points left of every boundary edge, where the common node
/// makes every triangle of the submesh positive. A counter-clockwise convex polygon, empty if
/// the half-planes have no common interior (the paper's Fig. 5b). Computed by clipping the
/// ring's bounding box by each edge's half-plane in turn, so degenerate or tangled rings give
/// an empty or small kernel, never a wrong one.
std::vector<Vec2> kernel(const std::vector<Vec2>& ring);
/// \brief kernel(ring) into \p out, reusing its storage and \p scratch's (no allocation once
/// they have grown: the smoother calls it for every visit).
void kernel(const std::vector<Vec2>& ring, std::vector<Vec2>& out, std::vector<Vec2>& scratch);

/// \brief The area centroid of a kernel (or of any convex polygon with positive area); for a
/// kernel of zero area (a segment or a point), the mean of its vertices.
Vec2 kernel_centroid(const std::vector<Vec2>& k);

/// \brief The smallest tau over the submesh triangles (node, ring[i], ring[i + 1]).
double submesh_min_tau(const Vec2& node, const std::vector<Vec2>& ring);

/// \brief The divergence-theorem gradient (Eq. 5-6): values[j] sits at centroids[j], the
/// centroids form the closed counter-clockwise dual path; G = (1/A) sum tau_j' n_j' l_j' with
/// tau_j' the mean of the two ends of each path segment, n l its outward normal times length
/// and A the path's area. Exact for a linear field. Zero if the path has no positive area.
Vec2 divergence_gradient(const std::vector<Vec2>& centroids, const std::vector<double>& values);

/// \brief The uphill direction of tau at the common node of a simple submesh: the divergence
/// gradient of the triangles' tau over their centroids (Eq. 6).
Vec2 dual_cell_gradient(const Vec2& node, const std::vector<Vec2>& ring);

/// \brief The breadth of a submesh: the larger side of its boundary's bounding box.
double submesh_breadth(const std::vector<Vec2>& ring);

/// \brief Per triangle (node, ring[j], ring[j + 1]): tau and its gradient with respect to
/// the node by forward differences with steps of 1 % of the submesh breadth (Eq. 7).
struct CellGradients {
    std::vector<double> tau;
    std::vector<Vec2> gradient;
    int worst = 0;  ///< j*, the triangle with the smallest tau (Eq. 9)
};
CellGradients perturbation_gradients(const Vec2& node, const std::vector<Vec2>& ring);

/// \brief The step factor gamma of Eq. 15 for the uphill direction G = g.gradient[g.worst]
/// (Eq. 8): the smallest (tau_j - tau_j*) / (G.G - G.G_j) over the triangles with G.G_j < 0,
/// so that no triangle falls below the improved worst one to first order; where that step
/// moves the node by less than \p min_move, the next smallest is taken. With no triangle
/// limiting it, the step that moves the node by \p free_move. Zero if G vanishes.
double untangling_step(const CellGradients& g, double min_move, double free_move);

}  // namespace turbo
