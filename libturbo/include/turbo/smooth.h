#pragma once
/// \file smooth.h
/// \brief Optimization-based smoothing of one layer (Kim & Cizmas 2002, "Optimization-Based
/// Smoothing"): the interior nodes move one at a time so that the smallest tau of their
/// submesh increases. This part moves interior nodes only; periodic and inlet/outlet nodes stay.

#include "turbo/stack.h"

namespace turbo {

/// \brief Options of smooth_layer.
struct SmoothOptions {
    int iterations = 50;       ///< sweeps at most
    double tolerance = 1e-6;   ///< stop when no node moves more than this times its submesh breadth
    int trials = 10;           ///< step halvings per node and sweep
};

/// \brief What smooth_layer did.
struct SmoothReport {
    int sweeps = 0;
    int moves = 0;                 ///< accepted node moves
    int empty_kernels = 0;         ///< simple submeshes without a valid region, last sweep
    double min_tau_before = 0.0, min_tau_after = 0.0;
    std::vector<double> min_tau_per_sweep;  ///< after each sweep
};

/// \brief Smooths the interior nodes of layer k in place. Every accepted move raises the
/// smallest tau of the node's submesh (Eq. 4), so the layer's smallest tau never decreases.
/// \throw InvalidInputError if the layer's interior is unset.
SmoothReport smooth_layer(LayerStack& stack, int k, const SmoothOptions& options = {});

}  // namespace turbo
