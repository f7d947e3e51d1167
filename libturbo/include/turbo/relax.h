#pragma once
/// \file relax.h
/// \brief Global relaxation of a layer: every movable node at once, by minimising
/// E = sum over triangles of (m0 / tau)^p, m0 the layer's min tau at the start.
///
/// Why, beside the paper's node-by-node smoothing (smooth.h): that smoothing raises the smallest
/// tau of one node's submesh at a time. Where mapping has stretched a whole region of a layer
/// (the hub of a strongly turning blade, at a fine resolution: hundreds of triangles, each a
/// few times longer one way than the other), every node is already at the best place for its
/// own submesh, and the region's min tau can rise only if many nodes move together. A large
/// power p makes E dominated by the worst triangles while staying smooth, so a gradient method
/// (L-BFGS) moves the whole region at once. Its first inverse Hessian is the inverse of the
/// layer's graph Laplacian (RelaxOptions::tuning.precondition), so one step spreads a node's pull over
/// the region around it: plain L-BFGS moves a region by about one ring of nodes per iteration,
/// so the iterations it needs grow with the resolution. E is infinite for an inverted triangle,
/// so the line search never inverts one; a layer is kept relaxed only if its min tau rose.
///
/// Node roles as for smoothing: interior nodes move freely; a periodic pair moves by one
/// displacement (its partner stays one offset away); an inlet or outlet node slides along the
/// line through its two neighbours on the line; O-grid interface nodes and corners stay.

#include "turbo/stack.h"

#include <vector>

namespace turbo {

/// \brief Options of relax_layers.
struct RelaxOptions {
    int iterations = 100;  ///< L-BFGS iterations per layer at most, >= 0 (more: slower, a bit better)
    /// Stop a layer when E fell by less than this fraction over its last 10 iterations; >= 0. E
    /// goes as the worst triangles, so 3 % of E is about 0.2 % of their soft minimum of tau.
    double tolerance = 3e-2;
    /// Threads, >= 1: the layers run in two chains outward from the source layer (after it), so
    /// at most two work at once; the chain done first lends its thread to the other. The result
    /// does not depend on it.
    int threads = 1;
    std::vector<int> layers;  ///< these layers (set ones); empty: every set layer
    bool periodic = true;     ///< move periodic pairs (else they stay)
    bool slide = true;        ///< slide inlet and outlet nodes (else they stay)
    /// \brief Expert tuning: the defaults suit every blade row we mesh.
    struct Tuning {
        int power = 16;  ///< p of E, 1 .. 64: the larger, the more E is the worst triangles
        /// L-BFGS correction pairs kept, >= 1: each is three vectors read twice an iteration, so fewer
        /// is less work per iteration; fewer than 5 lose quality, more gain little for the time.
        int history = 5;
        /// Precondition L-BFGS with the layer's graph Laplacian (see relax.cpp), so that a step
        /// moves a whole region; false: plain L-BFGS (a diagonal scaling only).
        bool precondition = true;
        /// Drop entries of the preconditioner's factor (the unit lower triangle of L D L^T) below this
        /// in magnitude; [0, 1), 0: the exact factor. Applying it is most of the time on large layers
        /// and small entries carry little: larger is faster, with a slightly worse minimum.
        double drop = 1e-3;
        /// This part of each chain's layers (rounded up) is relaxed once more after the chain: the
        /// worst in min tau of those that reached the iteration limit (still improving); [0, 1], 0:
        /// none. It lifts the worst layer, whose min tau is the stack's, at little cost.
        double again = 0.03;
        /// The chain done first helps the other only on layers of this many variables or more: on
        /// small layers handing a half's work over costs more than it saves. The result does not
        /// depend on it.
        int help_from = 20000;
        /// The periodic ribs' turn limit at a node, degrees, as SmoothOptions::tuning.rib_turn:
        /// E gains a barrier term per rib node, (m0 / q)^p with q = (cos turn - cos cap) /
        /// (1 - cos cap), growing as the turn nears its cap (the limit, or the node's turn when
        /// relaxation starts if more, plus `rib_slack`) like a triangle's as tau nears 0; the
        /// smoothing after the relaxation (smooth_and_swap) fairs what lies past the limit.
        /// [0, 90), 0: no limit (the ribs may zigzag).
        double rib_turn = 15.0;
        /// Degrees past the limit the barrier's cap lies, >= 0: the barrier is soft well short of
        /// its cap, so a cap at the limit would hold the turns well inside it and stiffen the
        /// descent (rotor88 at 730,836 nodes: min tau 0.41 with a cap one degree past the turns,
        /// 0.51 with 9, 0.52 moving the pairs freely).
        double rib_slack = 9.0;
    };
    Tuning tuning;
};

/// \brief What relaxation did on one layer.
struct RelaxReport {
    int layer = 0;
    bool relaxed = false;  ///< false if left alone: unset, an inverted triangle, or nothing moves
    bool kept = false;     ///< the relaxed positions were kept (the min tau rose)
    int iterations = 0;    ///< in all, both passes if it was relaxed again
    bool again = false;    ///< relaxed a second time (RelaxOptions::tuning.again)
    /// The part of the previous layer's displacement it started from (1, 1/2, 1/4 or 1/8; 0:
    /// from its own points: the first layer of a chain, where no part lowered E, or after a
    /// layer that was relaxed but not kept; a layer left alone passes the displacement before
    /// it on)
    double inherited = 0.0;
    int variables = 0;  ///< degrees of freedom
    double min_tau_before = 0.0, min_tau_after = 0.0;
};

/// \brief Relaxes the layers (see the file's description), in two chains outward from the
/// source layer (at most two threads at once).
/// A layer with an inverted triangle is left alone (smoothing untangles; relaxation needs a
/// valid start). \throw InvalidInputError if an option is out of range or a listed layer does
/// not exist or is unset.
std::vector<RelaxReport> relax_layers(LayerStack& stack, const RelaxOptions& options = {});

/// \brief Checks every field of \p options (and of the options it holds) against its range.
/// \throw InvalidOptionError naming the first field out of range.
void validate(const RelaxOptions& options);

}  // namespace turbo
