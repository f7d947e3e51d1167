#pragma once
/// \file improve.h
/// \brief The coupling of smoothing and edge swapping (Kim & Cizmas 2002: optimization-based
/// smoothing and edge swapping alternated, their "MS + ES"): rounds of smooth.h's smoothing and
/// swap.h's swapping until the swapping finds nothing, with relax.h's relaxation of every layer
/// and polish.h's angle polish added.

#include "turbo/polish.h"
#include "turbo/relax.h"
#include "turbo/smooth.h"
#include "turbo/stack.h"
#include "turbo/swap.h"

#include <functional>
#include <vector>

namespace turbo {

/// \brief One round of smooth_and_swap.
struct ImproveRound {
    int sweeps = 0, moves = 0;  ///< smoothing, summed over layers
    int swaps = 0;
    double min_tau = 0.0;       ///< after the round, over the layers
};

/// \brief Options of the smoothing-swapping coupling.
struct ImproveOptions {
    SmoothOptions smooth;
    SwapOptions swap;
    int max_rounds = 50;  ///< smooth + swap rounds at most
    /// After the rounds, polish the angles (polish_angles on the same layers, `smooth.threads`
    /// at a time): the triangles' angles toward [polish.min_angle, polish.max_angle], no
    /// layer's min tau lower.
    bool angles = true;
    PolishOptions polish;
    /// After the rounds, relax every layer (relax_layers with `smooth.threads` and the same
    /// periodic and sliding switches; all the layers' nodes, whatever `smooth.nodes` lists):
    /// node-by-node smoothing and swapping leave stretched regions that only a move of all
    /// their nodes at once improves. Then one more swapping, on the relaxed points (a round
    /// without smoothing: the relaxation moved every node), and the polish. (Rounds of
    /// smoothing and swapping again after the relaxation were measured on rotor88 at 730,836
    /// nodes: 0.4147 against 0.4087, for 1.3 s more, and at 10 million nodes twice the stage's
    /// time: not done.)
    bool relax = true;
    /// With `relax` (and not `relax_first`): the rounds before the relaxation at most (more, up
    /// to `max_rounds`, while the swapping counts an inverted triangle: the relaxation leaves a
    /// layer with one alone). The
    /// relaxation moves every node from where the rounds left them, so later rounds' node-by-node
    /// smoothing is undone, and the swaps it leads to are chosen for points that then move.
    /// Measured on rotor88 (`--add 0`; one round against rounds until settled): 730,836 nodes
    /// 0.5289 against 0.5147, the stage 1.8 s against 3.4 s; 2.5 million nodes 0.4949 against
    /// 0.4700, 9.8 s against 24.5 s.
    int rounds_before_relax = 1;
    /// With `relax`: relax before the rounds instead (node insertion's settling, whose rounds
    /// then settle its changes and the relaxed positions together: as good there, and cheaper).
    bool relax_first = false;
    RelaxOptions relaxation;
    /// Called after each round (progress reports); must not throw.
    std::function<void(const ImproveRound&)> on_round;
};

/// \brief What smooth_and_swap did.
struct ImproveReport {
    std::vector<ImproveRound> rounds;
    /// The last round's swapping found nothing to swap, or (the swapping after the relaxation)
    /// ran until a pass found nothing: no edge's swap improves its tube at the final points
    /// (within `swap.max_passes`; a seeded swapping only if it found nothing).
    bool converged = false;
    double min_tau_before = 0.0, min_tau_after = 0.0;
    int inverted_after = 0;
    PolishReport polish;  ///< the angle polishing after the rounds (ImproveOptions::angles)
    /// \brief Where the time went (wall seconds; turbo mesh --timings): the smoothing of the
    /// rounds, their swapping (and the swapping after the relaxation), the relaxation, the polish.
    double seconds_smoothing = 0.0, seconds_swapping = 0.0, seconds_relaxation = 0.0, seconds_polish = 0.0;
    /// The relaxation (ImproveOptions::relax), per layer; empty if it did not run.
    std::vector<RelaxReport> relaxation;
};

/// \brief The paper's coupling: rounds of smoothing every layer (to its own tolerances) then
/// swapping, until a round's swapping finds nothing to swap (so the smoothed state is a fixed
/// point of both) or `max_rounds`; then (ImproveOptions::relax) every layer is relaxed
/// (relax.h; before the rounds with `relax_first`; after at most `rounds_before_relax` rounds
/// otherwise, followed by one round of swapping alone, reported as a round of no sweeps); then
/// (ImproveOptions::angles) the angles are polished. Smoothing, relaxation and polishing use the same layers as swapping. With
/// \p memory (see SmoothMemory), smoothing starts from what earlier calls with the same
/// smoothing options learned, and leaves what this one learned (the swapped quads' corners
/// and the relaxed layers forgotten): the same result.
ImproveReport smooth_and_swap(LayerStack& stack, const ImproveOptions& options = {}, SmoothMemory* memory = nullptr);

}  // namespace turbo
