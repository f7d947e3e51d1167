#pragma once
/// \file quality.h
/// \brief Mesh quality: the metric tau of Kim & Cizmas (Eq. 1), angles, and per-layer
/// statistics of a stack.

#include "turbo/geometry.h"
#include "turbo/ogrid.h"
#include "turbo/stack.h"

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

namespace turbo {

/// \brief tau = C (E12 x E13) / (|E12|^2 + |E13|^2 + |E23|^2) with C = 2 sqrt(3): 1 for an
/// equilateral counter-clockwise triangle, 0 degenerate, negative inverted. \cite Kim & Cizmas
/// 2002, Eq. 1.
/// (Inline: the smoother evaluates it hundreds of millions of times. C is a constant
/// expression: the library is built with -frounding-math for CGAL, under which std::sqrt(3.0)
/// would be evaluated at run time on every call; std::numbers::sqrt3 is the same double.)
inline double tau(const Vec2& a, const Vec2& b, const Vec2& c) {
    constexpr double C = 2.0 * std::numbers::sqrt3;
    const Vec2 e12 = b - a, e13 = c - a, e23 = c - b;
    const double den = e12.squaredNorm() + e13.squaredNorm() + e23.squaredNorm();
    if (den == 0.0) return 0.0;
    return C * cross(e12, e13) / den;
}

/// \brief The three interior angles in degrees (of the unsigned triangle).
std::array<double, 3> angles_deg(const Vec2& a, const Vec2& b, const Vec2& c);

/// \brief The corners of face \p f on layer \p k, in the face's (counter-clockwise) order.
std::array<Vec2, 3> face_corners(const LayerStack& stack, int k, OpenMesh::FaceHandle f);

/// \brief The vertex indices of face \p f in the order face_corners gives its corners: found
/// once, they serve every layer (a tube's triangles are the same vertices on each).
std::array<int, 3> face_vertices(const TriMesh& mesh, OpenMesh::FaceHandle f);

/// \brief tau of the triangle \p t (vertex indices, as face_vertices gives them) on the layer
/// whose coordinates are \p xy (LayerStack::coordinates): the same value as tau of its
/// face_corners.
inline double tau(const std::vector<OpenMesh::Vec2d>& xy, const std::array<int, 3>& t) {
    const auto& a = xy[static_cast<std::size_t>(t[0])];
    const auto& b = xy[static_cast<std::size_t>(t[1])];
    const auto& c = xy[static_cast<std::size_t>(t[2])];
    return tau(Vec2(a[0], a[1]), Vec2(b[0], b[1]), Vec2(c[0], c[1]));
}

/// \brief Statistics of one layer.
struct LayerQuality {
    int layer = 0;
    double span = 0.0;
    bool set = false;  ///< interior nodes set; if not, only the O-grid is scored
    int nodes = 0, triangles = 0;
    double min_tau = 0.0, mean_tau = 0.0, p1_tau = 0.0;  ///< p1: 1st percentile
    int inverted = 0;                                    ///< triangles with tau <= 0
    double min_angle = 0.0, max_angle = 0.0;
    OGridQuality ogrid;
    double periodic_error = 0.0;  ///< max |upper - lower - (0, period)| over pairs
    double rib_turning = 0.0;     ///< largest turn (deg) of the periodic rib at one of its nodes
};

/// \brief The lower periodic rib's nodes (VertexRole::periodic_lower) with their two rib
/// neighbours, as vertex indices (prev, node, next) along the rib from the inlet to the outlet;
/// the upper rib is the same one period away. The turn at a node is the angle between the rib
/// edges that meet there.
std::vector<std::array<int, 3>> lower_rib_nodes(const LayerStack& stack);

/// \brief The turn in degrees between the edges a->b and b->c (0 for a straight line).
double turning_deg(const Vec2& a, const Vec2& b, const Vec2& c);

/// \brief Statistics of every layer, \p threads layers at a time (the same result for any count).
std::vector<LayerQuality> stack_quality(const LayerStack& stack, int threads = 1);

/// \brief The worst over the set layers of a stack: min tau, inverted triangles (summed),
/// smallest and largest angle.
struct OverallQuality {
    double min_tau = 1.0;
    int inverted = 0;
    double min_angle = 180.0, max_angle = 0.0;
};
OverallQuality overall_quality(const LayerStack& stack, int threads = 1);

}  // namespace turbo
