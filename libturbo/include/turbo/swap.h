#pragma once
/// \file swap.h
/// \brief Edge swapping on the shared topology (Kim & Cizmas 2002, "Edge Swapping"): an
/// interior edge and its two triangles on every layer form a quad-tube; the edge is flipped
/// (one OpenMesh flip, so every layer changes at once) only if the smallest tau over the tube's
/// triangles rises. Lawson's rule with tau in place of the minimum angle, on all layers at once.

#include "turbo/stack.h"

#include <vector>

namespace turbo {

/// \brief Options of swap_edges.
struct SwapOptions {
    int max_passes = 20;      ///< passes over every edge at most, >= 0 (each runs its queue dry)
    std::vector<int> layers;  ///< the layers the tube spans; empty: every layer whose interior is set
    /// The edges queued first; empty: every edge. Flips re-queue their neighbours as always, so
    /// swapping spreads from here as far as it improves. Later passes take every edge only if
    /// this is empty.
    std::vector<int> seed;
    /// Measure min tau and the inverted count before and after (the report's fields; two passes
    /// over every tube). Callers that need only the swaps turn it off.
    bool measure = true;
    /// Rebuild the halfedge structure after swapping (the layout a file copy would have).
    /// Callers that make further changes and rebuild once at the end turn it off.
    bool rebuild = true;
    /// \brief Expert tuning: the defaults suit every blade row we mesh.
    struct Tuning {
        double margin = 1e-12;  ///< >= 0: a swap must raise its tube's min tau by more (no cycling)
    };
    Tuning tuning;
};

/// \brief The quad-tube of one edge: its min tau now and after a flip, over the tube's layers.
struct TubeQuality {
    bool swappable = false;         ///< interior edge whose flip OpenMesh allows
    double before = 0.0;            ///< min tau of the edge's two triangles over the layers
    double after = 0.0;             ///< the same for the two triangles of the flipped edge
    bool creates_inverted = false;  ///< the flip inverts a triangle on a layer where none was
    /// Whether swap_edges would flip it.
    bool improves(double margin) const { return swappable && !creates_inverted && after > before + margin; }
};

/// \brief The tube of edge \p e over \p layers (which must be set).
TubeQuality tube_quality(const LayerStack& stack, OpenMesh::EdgeHandle e, const std::vector<int>& layers);

/// \brief What swap_edges did.
struct SwapReport {
    std::vector<int> swaps_per_pass;
    int swaps = 0;
    double min_tau_before = 0.0, min_tau_after = 0.0;  ///< over the tube's layers
    int inverted_before = 0, inverted_after = 0;       ///< triangles with tau <= 0, same layers
    std::vector<int> corners;                          ///< the vertices of every flipped quad (ascending, once each)
};

/// \brief Swaps edges until no swap improves its tube. Each pass queues every interior edge,
/// worst tube first, and flips while the queue lasts, re-queueing the four outer edges of each
/// flipped quad; passes repeat until one makes no swap or `max_passes` is reached. Every swap
/// raises the smallest tube value it touches, so the sorted tube values rise lexicographically
/// and the queue terminates. Vertices, roles, partners and coordinates are untouched; only the
/// faces change. \throw InvalidInputError if a listed layer is unset or out of range.
SwapReport swap_edges(LayerStack& stack, const SwapOptions& options = {});

/// \brief Checks every field of \p options (and of the options it holds) against its range.
/// \throw InvalidOptionError naming the first field out of range.
void validate(const SwapOptions& options);

}  // namespace turbo
