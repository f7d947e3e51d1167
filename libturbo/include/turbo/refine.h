#pragma once
/// \file refine.h
/// \brief Node insertion (Kim & Cizmas 2002, "Node Insertion"): new vertices at the centroids of
/// the worst triangle tubes (on each layer the centroid of that layer's triangle: one new vertex
/// of the shared topology), a fraction of the requested count at a time, each batch followed by
/// smoothing and swapping until they settle.

#include "turbo/swap.h"

#include <functional>
#include <vector>

namespace turbo {

/// \brief Options of refine.
struct RefineOptions {
    int add = 400;               ///< vertices to insert (the paper: 400)
    double step_fraction = 0.25; ///< per batch, this fraction of `add` (at least one vertex)
    ImproveOptions improve;      ///< the smoothing and swapping after each batch
    int max_failures = 8;        ///< batches undone (they lowered the min tau) before giving up
    /// Called after each batch with the vertices inserted so far and `add`; must not throw.
    std::function<void(int inserted, int total)> on_step;
};

/// \brief One batch of insertions.
struct RefineStep {
    int inserted = 0;      ///< in this batch
    double worst = 0.0;    ///< the worst tube's min tau before the batch
    int swaps = 0, rounds = 0;
    double min_tau = 0.0;  ///< after the batch's smoothing and swapping
    bool rejected = false; ///< the batch lowered the min tau and was undone
};

/// \brief What refine did.
struct RefineReport {
    int inserted = 0;
    std::vector<RefineStep> steps;
    bool converged = false;  ///< the last batch's smoothing and swapping settled
    double min_tau_before = 0.0, min_tau_after = 0.0;
    int inverted_after = 0;
};

/// \brief The min tau of face \p f over every layer: its tube's worst.
double tube_min_tau(const LayerStack& stack, OpenMesh::FaceHandle f);

/// \brief Inserts up to options.add vertices in batches: each batch splits the worst tubes
/// (lowest min tau over the layers, ties by face index) whose triangle is positive on every
/// layer, no two split faces sharing a vertex, at each layer's centroid, then smooths and
/// swaps. A centroid split of a positive triangle gives three positive triangles, so insertion
/// never inverts anything. A batch after which the min tau is lower than before it is undone
/// and the next candidates are tried; after `max_failures` such batches (or with no candidate
/// left) insertion stops short of `add`, so refine never lowers the min tau.
/// \throw InvalidInputError if a layer is unset or the options are out of range.
RefineReport refine(LayerStack& stack, const RefineOptions& options = {});

}  // namespace turbo
