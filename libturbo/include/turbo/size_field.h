#pragma once
/// \file size_field.h
/// \brief The target length scale of node insertion's size candidates (refine.h): the source
/// mesh's size field (the O-grid ring's spacing, growing with the distance from the ring), on
/// every layer from that layer's own ring. The paper's node insertion (Kim & Cizmas 2002, "Node
/// Insertion") picks tubes by quality; this length scale adds the tubes too large for it.

#include "turbo/stack.h"

#include <vector>

namespace turbo {

/// \brief The target length scale of every layer: the source mesh's size field, each layer
/// with its own O-grid ring: at x, the smallest over the ring nodes i (and their images one
/// pitch up and down) of spacing_i + grading |x - ring_i|, so that it follows the ring's spacing
/// next to the O-grid (finer toward the tip of a rotor, where the ring is shorter) and grows
/// away from it as the source mesh does.
class SizeField {
public:
    /// \brief From the ring of every layer of \p stack; \p grading as the source mesh's.
    /// \throw InvalidInputError if \p grading is not a positive number.
    explicit SizeField(const LayerStack& stack, double grading = 0.8);
    /// \brief The length scale at \p x on layer \p k.
    double at(int k, const Vec2& x) const;
    /// \brief The tube's size against the length scale: over the layers, the largest ratio of
    /// the triangle's equilateral side (the side of the equilateral triangle of its area) to the
    /// length scale at its centroid.
    double ratio(const LayerStack& stack, OpenMesh::FaceHandle f) const;

private:
    /// A ring node and its spacing.
    struct Site {
        Vec2 r;
        double h;
    };
    /// A box of the sites [begin, end) (a k-d tree node); children, if any, at `left` and `left + 1`.
    struct Box {
        double lo_x, hi_x, lo_y, hi_y, min_h;
        int begin, end, left;
    };
    double grading_, period_;
    std::vector<std::vector<Site>> sites_;  ///< per layer, in the tree's order
    std::vector<std::vector<Box>> boxes_;   ///< per layer, the root first
};

}  // namespace turbo
