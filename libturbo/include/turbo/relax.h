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
/// layer's graph Laplacian (RelaxOptions::precondition), so one step spreads a node's pull over
/// the region around it: plain L-BFGS moves a region by about one ring of nodes per iteration,
/// so its iterations needed grow with the resolution (rotor88 at 730,000 nodes, 100 iterations:
/// 0.52 min tau after swapping against 0.41 plain). E is infinite for an inverted triangle, so the
/// line search never inverts one; a layer is kept relaxed only if its min tau rose.
///
/// Node roles as for smoothing: interior nodes move freely; a periodic pair moves by one
/// displacement (its partner stays one offset away); an inlet or outlet node slides along the
/// line through its two neighbours on the line; O-grid interface nodes and corners stay.

#include "turbo/stack.h"

#include <vector>

namespace turbo {

/// \brief Options of relax_layers.
struct RelaxOptions {
    int power = 16;            ///< p of E (1 .. 64): the larger, the more E is the worst triangles
    /// L-BFGS iterations per layer at most. Measured on rotor88 (min tau of the final mesh):
    /// 100 reaches 0.47 at the paper's 106,080 nodes and 0.45 at 770,000 (400: 0.51 there, 19 %
    /// more time in all); the relaxation costs about a tenth of a second at the paper's size.
    int iterations = 100;
    /// Stop when E fell by less than this fraction over the last 10 iterations. E is ruled by
    /// the worst triangles, and E^(1/p) goes as m0 over a soft minimum of tau: 3 % of E in 10
    /// iterations is 0.19 % of that minimum (3e-3: 0.019 %). Measured on rotor88 with `--add 0`
    /// (`tests/bench/scaling.sh` sizes; wall seconds, to `.om` except at 10 million, final min
    /// tau), 3e-3 / 2e-2 / 3e-2: 730,836 nodes 2.19 / - / 1.88 s, 0.5321 / - / 0.5284; 2.5
    /// million 8.85 / - / 7.23 s, 0.5125 / - / 0.5002; 10 million to `.cgns` 47.2 / 42.7 / 40.4
    /// s, 0.4197 / 0.4022 / 0.4069 (max angle 134.10 / 134.77 / 134.45 deg); at the paper's
    /// resolution with node insertion the same quality (0.4860 / - / 0.4871) in 7 % less time. Earlier rounds' code, 1e-4 / 3e-3 /
    /// 1e-2: 730,836 nodes 7,840 / 4,294 / 3,441 iterations, 0.5289 / 0.5301 / 0.5310; 10
    /// million 0.4199 / 0.4283 / 0.4178.
    double tolerance = 3e-2;
    /// L-BFGS correction pairs kept: each is three vectors, read twice per iteration, so fewer
    /// pairs are less work per iteration (where the limit lies was not isolated: fusing the
    /// two-loop's passes to read each vector once was slower). Measured on rotor88 with
    /// `--add 0` (relaxation seconds, final min tau), 8 against 5 pairs: 730,836 nodes 0.80 /
    /// 0.5324 against 0.75 / 0.5321; 2.5 million 4.03 / 0.5131 against 3.84 / 0.5125; 10 million
    /// 26.8 / 0.4202 against 24.5 / 0.4197 (max angle 134.67 against 134.10 deg); at the paper's
    /// resolution with node insertion the same time, rotor88 0.4865 against 0.4860. 3 and 4
    /// pairs at 10 million: 0.4122 and 0.3906; 12: 0.4179 and slower.
    int history = 5;
    /// Precondition L-BFGS with the layer's graph Laplacian (see relax.cpp), so that a step
    /// moves a whole region; false: plain L-BFGS (a diagonal scaling only).
    bool precondition = true;
    /// Entries of the preconditioner's factor smaller than this in magnitude (the unit lower
    /// triangle of L D L^T) are dropped; 0: the exact factor; [0, 1). Applying the factor is most of the
    /// relaxation's time on large layers, and its small entries carry little. Measured on rotor88
    /// with `--add 0`, 21 layers of 39,132 free nodes each (10 million nodes' layers), entries
    /// kept / relaxation seconds / final min tau, drop 0, 3e-4, 1e-3, 1e-2: 1.21 M / 10.2 / 0.3974,
    /// 0.76 M / 8.0 / 0.3994, 0.62 M / 7.2 / 0.3996, 0.35 M / 6.2 / 0.3882; at 10 million nodes
    /// 1e-3 takes 36 s against 50 (min tau 0.4161 against 0.4283), both before large source
    /// meshes were numbered along a Hilbert curve. At the paper's resolution with node
    /// insertion, rotor88 0.4861 against 0.4845.
    double drop = 1e-3;
    /// Of each chain's layers (see threads), this part (rounded up: at least one layer of a
    /// chain when above 0) are relaxed once more from their relaxed points, after the chain: the
    /// worst in min tau among those that reached the iteration limit (none if the limit is 0).
    /// The stack's min tau is its worst layer's, and a layer at the limit was still improving;
    /// [0, 1], 0: none. Measured on rotor88 with `--add 0` at 10 million nodes (201 layers,
    /// chains of 101 and 100), final min tau and angles: none 0.3976 (14.79 .. 135.44 deg), 0.03
    /// (4 + 3 layers) 0.4202 (16.00 .. 134.67); the 11 worst of all layers, an earlier form,
    /// 0.4226; the worst layer rose from 0.3947 to 0.4423. The chain done first relaxes its
    /// layers again while the other still runs, so the relaxation took no longer in all (36.4 s
    /// against 36.1).
    double again = 0.03;
    bool periodic = true;      ///< move periodic pairs (else they stay)
    bool slide = true;         ///< slide inlet and outlet nodes (else they stay)
    /// Threads: the layers run in two chains outward from the source layer (after the source
    /// layer itself), so at most two work at once; the chain done first lends its thread to the
    /// other (each layer's vector work, energy and preconditioner solve in two halves). The result
    /// does not depend on it.
    int threads = 1;
    /// The chain done first helps the other only if a layer has this many variables or more: on
    /// small layers a half's work is shorter than handing it over (rotor88 at 85,629 nodes, 2,000
    /// variables a layer: the swapping stage took 0.07 s against 0.055 with help; at 10 million
    /// nodes, 78,000 variables, helped layers ran 1.25 times as fast). The result does not
    /// depend on it.
    int help_from = 20000;
    std::vector<int> layers;   ///< these layers (set ones); empty: every set layer
};

/// \brief What relaxation did on one layer.
struct RelaxReport {
    int layer = 0;
    bool relaxed = false;      ///< false if left alone: unset, an inverted triangle, or nothing moves
    bool kept = false;         ///< the relaxed positions were kept (the min tau rose)
    int iterations = 0;        ///< in all, both passes if it was relaxed again
    bool again = false;        ///< relaxed a second time (RelaxOptions::again)
    /// The part of the previous layer's displacement it started from (1, 1/2, 1/4 or 1/8; 0:
    /// from its own points: the first layer of a chain, where no part lowered E, or after a
    /// layer that was relaxed but not kept; a layer left alone passes the displacement before
    /// it on)
    double inherited = 0.0;
    int variables = 0;         ///< degrees of freedom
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
