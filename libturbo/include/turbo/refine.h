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
    /// Called after each batch with the vertices inserted so far and `add`; must not throw.
    std::function<void(int inserted, int total)> on_step;
};

/// \brief One batch of insertions.
struct RefineStep {
    int inserted = 0;      ///< in this batch
    double worst = 0.0;    ///< the worst tube's min tau before the batch
    int swaps = 0, rounds = 0;
    double min_tau = 0.0;  ///< after the batch's smoothing and swapping
    int rejected = 0;      ///< candidates tried and undone (they did not help)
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

/// \brief Inserts up to options.add vertices in batches of `step_fraction` of it. Candidates are
/// the tubes with the lowest min tau over the layers whose triangle is positive on every layer;
/// each is split at every layer's own centroid (three positive triangles: nothing inverts), the
/// edges around the new vertex are swapped and it and its neighbours smoothed on every layer;
/// the insertion is kept only if the min tau of the triangles around it rose and the overall
/// min tau did not fall, else undone, and the midpoint of the edge opposite the triangle's
/// largest angle (on its worst layer; interior edges only) is tried the same way. Candidates
/// near a kept insertion wait for the next batch; after each batch the whole stack is smoothed
/// and swapped until it settles. A batch keeping fewer than 1/20 of its vertices is the last, so
/// insertion may stop short of `add`. refine never lowers the min tau.
/// \throw InvalidInputError if a layer is unset or the options are out of range.
RefineReport refine(LayerStack& stack, const RefineOptions& options = {});

}  // namespace turbo
