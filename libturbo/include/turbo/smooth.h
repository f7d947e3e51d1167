#pragma once
/// \file smooth.h
/// \brief Optimization-based smoothing (Kim & Cizmas 2002, "Optimization-Based Smoothing"):
/// the nodes of a layer move one at a time so that the smallest tau of their submesh (the
/// triangles around them) increases.
///
/// Per node: the submesh boundary is classified (submesh.h); a simple one starts from the
/// centroid of its kernel and steps along the divergence-theorem gradient by 10 % of the
/// distance to the kernel's boundary, halved until the submesh's min tau rises; a tangled or
/// inverted one steps along the worst cell's perturbation gradient by Eq. 15. A move is kept
/// only if the submesh's min tau rises, so a layer's min tau never decreases.
///
/// Node roles: O-grid interface nodes and corners stay. A periodic node and its partner move
/// together by the same displacement, optimised on the ghost submesh made of the triangles of
/// both (the partner's shifted by one pitch, the paper's Fig. 2c). An inlet or outlet node
/// slides along its line, optimised on its submesh mirrored across the line.
///
/// smooth_planar applies the same smoother to a plain planar triangle mesh (PlanarMesh).

#include "turbo/stack.h"

#include <array>
#include <memory>
#include <vector>

namespace turbo {

/// \brief Options of the smoother.
struct SmoothOptions {
    int iterations = 100;         ///< sweeps per layer at most, >= 0
    double tolerance = 1e-6;      ///< stop when a sweep's largest move / submesh breadth is at most this
    double tau_tolerance = 1e-6;  ///< ... and the layer's min tau changed by at most this (both >= 0)
    int threads = 1;              ///< layers in parallel, >= 1 (the result does not depend on it)
    std::vector<int> layers;      ///< smooth_layers: these layers (set); empty: every set layer
    /// Only these vertices may move (a periodic pair if either is listed); empty: every vertex.
    /// The report's min tau and inverted counts then cover the triangles they touch only.
    std::vector<int> nodes;
    bool periodic = true;  ///< move periodic pairs (else they stay)
    bool slide = true;     ///< slide inlet and outlet nodes (else they stay)
    /// \brief Expert tuning: the defaults suit every blade row we mesh.
    struct Tuning {
        int trials = 10;  ///< step halvings per node and sweep, >= 1
        /// A periodic pair's move may not turn the rib by more than this many degrees at the
        /// node or at its rib neighbours (nor more than it already does there), so the
        /// periodic surfaces stay smooth; [0, 90), 0: no limit (the paper's free move, which
        /// lets the ribs zigzag).
        double rib_turn = 15.0;
        /// Before the sweeps, move each pair whose rib turns past the limit (at the node or its
        /// rib neighbours) toward its rib neighbours' midpoint, as far as lowers those turns
        /// with no triangle worse than the layer's worst. smooth_and_swap does so, with no
        /// sweeps, after each relaxation (whose barrier has a slack); done at every smoothing
        /// run it would move a layer's pairs apart from its neighbours' where the built rib
        /// bends past the limit, and kink the prisms between them.
        bool fair_ribs = false;
    };
    Tuning tuning;
};

/// \brief What smoothing did on one layer. Sweeps stop when the largest move is within
/// `tolerance` and the min tau changed by at most `tau_tolerance`, or after `iterations`.
struct SmoothReport {
    int layer = 0;
    bool smoothed = false;  ///< false for a layer whose interior is unset (left alone)
    int movable = 0;        ///< nodes (or periodic pairs) that may move
    int sweeps = 0;
    int moves = 0;                            ///< accepted moves
    int periodic_moves = 0, slide_moves = 0;  ///< of which periodic pairs, inlet/outlet nodes
    int empty_kernels = 0;                    ///< simple submeshes without a valid region (Fig. 5b), last sweep
    std::vector<int> empty_kernel_nodes;      ///< their vertices (the lower one of a periodic pair)
    double min_tau_before = 0.0, min_tau_after = 0.0;
    int inverted_before = 0, inverted_after = 0;  ///< triangles with tau <= 0
    std::vector<double> min_tau_per_sweep;        ///< after each sweep
};

/// \brief Smooths layer k in place.
/// \throw InvalidInputError if k is out of range or the layer's interior is unset.
SmoothReport smooth_layer(LayerStack& stack, int k, const SmoothOptions& options = {});

/// \brief What smoothing runs learned about each layer's nodes, for the next run on the same
/// stack with the same options: the nodes whose last visit left them where they were with
/// nothing they read (their triangles' corners) moved since. A visit is a function of those
/// alone, so such a node would stay again: the next run starts with them skipped (and repeats
/// their empty-kernel verdicts) instead of visiting every node once more, and gives the same
/// positions as a run without the memory. A change to a node's triangles other than by
/// smoothing (a swap) must be forgotten first.
class SmoothMemory {
public:
    /// \brief Forgets what is known of vertex \p v on every layer (and of the node whose
    /// periodic pair it belongs to: call it for both ends of a pair or for either, as known).
    void forget(int v);
    /// \brief Forgets everything known of layer \p k (its points were set anew).
    void forget_layer(int k);

private:
    friend std::vector<SmoothReport> smooth_layers(LayerStack&, const SmoothOptions&, SmoothMemory*);
    std::vector<std::vector<char>> idle_;   // per layer, per vertex: 1 = would stay
    std::vector<std::vector<char>> empty_;  // per layer, per vertex: its last visit found an empty kernel
};

/// \brief Smooths every layer whose interior is set (or the layers listed in the options),
/// `options.threads` layers at a time.
/// Layers are independent, so the result is the same for any thread count. With \p memory,
/// nodes known to stay are not visited again, and the memory is updated (see SmoothMemory).
/// \throw InvalidInputError if a listed layer is out of range or unset.
std::vector<SmoothReport> smooth_layers(LayerStack& stack, const SmoothOptions& options = {},
                                        SmoothMemory* memory = nullptr);

/// \brief smooth_layers for a stack just mapped, each layer starting near where its smoothing
/// will end: from its points moved by the displacement (from the start to the smoothed points)
/// of layers smoothed before it: all of that, half or none, whichever leaves the largest min
/// tau. The layers an even number of layers from the source go outward in two chains, each from
/// the one two layers nearer the source (the source layer from its own points); every other
/// layer from the mean of its two neighbours' (or the one it has). Neighbouring layers are
/// nearly alike, so the start is close: smoothing takes fewer sweeps, and leaves fewer layers
/// inverted, than from the mapped points. Up to two threads take whatever layer is ready; the
/// result does not depend on the thread count or the order.
/// A report's "before" figures are those of the layer's start (its warm-started points).
/// \throw InvalidInputError as smooth_layers.
std::vector<SmoothReport> smooth_layers_outward(LayerStack& stack, const SmoothOptions& options = {});

/// \brief Smoothing of a few nodes, one layer at a time: the plan (which nodes move and how) is
/// built once, from the triangles around `options.nodes` alone, and serves every layer, so a
/// caller can smooth the layers in its own order and stop early (node insertion's trials).
/// run(k) moves layer k's nodes exactly as smooth_layers with the same options does; its report
/// scores the triangles around the nodes. `options.layers` and `options.threads` are not used.
class NodeSmoother {
public:
    /// \throw InvalidInputError if options.nodes is empty or an option is out of range.
    NodeSmoother(const LayerStack& stack, const SmoothOptions& options);
    ~NodeSmoother();
    NodeSmoother(const NodeSmoother&) = delete;
    NodeSmoother& operator=(const NodeSmoother&) = delete;
    /// \brief Smooths layer k of \p stack (the stack of the constructor, its topology unchanged).
    /// \throw InvalidInputError if k is out of range or the layer is unset.
    SmoothReport run(LayerStack& stack, int k) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// \brief A planar triangle mesh: points in the plane, counter-clockwise triangles.
struct PlanarMesh {
    std::vector<Vec2> points;
    std::vector<std::array<int, 3>> triangles;
};

/// \brief Checks that \p mesh is a manifold triangulation usable by smooth_planar: indices in
/// range, no repeated corner, every edge in at most two triangles with opposite orientations,
/// every vertex's triangles one fan.
/// \throw InvalidInputError naming the face or vertex.
void check_planar_mesh(const PlanarMesh& mesh);

/// \brief Smooths the interior nodes of a planar mesh in place; its boundary nodes stay. A
/// clockwise mesh (negative total area) is smoothed as its mirror image, so either orientation
/// works. \throw InvalidInputError as check_planar_mesh.
SmoothReport smooth_planar(PlanarMesh& mesh, const SmoothOptions& options = {});

/// \brief Checks every field of \p options (and of the options it holds) against its range.
/// \throw InvalidOptionError naming the first field out of range.
void validate(const SmoothOptions& options);

}  // namespace turbo
