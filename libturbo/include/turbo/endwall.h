#pragma once
/// \file endwall.h
/// \brief Layers clustered at an endwall made to follow the endwall's layer: where layers lie
/// much closer than the triangles are wide, each smoothed on its own would differ from its
/// neighbour by more than the spanwise spacing and the prisms between would twist or fold.

#include "turbo/stack.h"

#include <vector>

namespace turbo {

/// \brief Options of follow_endwalls.
struct EndwallOptions {
    int threads = 1;  ///< worker threads, >= 1; the result does not depend on it
};

/// \brief What follow_endwalls did.
struct EndwallReport {
    std::vector<int> layers;   ///< the layers moved, ascending
    double hub_zone = 0.0;     ///< span fraction of the last layer moved at the hub (0: none)
    double shroud_zone = 0.0;  ///< the same at the shroud, measured from it
    int reduced = 0;           ///< layers whose weight was lowered to keep every triangle positive
};

/// \brief Walking away from each endwall, layer k's triangle-region nodes (interior, periodic,
/// inlet and outlet) move to (1 - w) of their own place plus w of layer k -1's (toward the
/// endwall, already moved) carried onto layer k: each node moved by the inverse-square weighted
/// displacement of the O-grid ring and the corners, inlet and outlet nodes kept on their line,
/// periodic pairs moved alike. w = 1 - (spacing to that layer) / (the uniform spacing 1 /
/// (layers - 1)): neighbouring layers then differ by their geometry's change plus a part of
/// their own meshes' difference proportional to their spacing. The walk ends at the first
/// layer with w <= 0. Where a blend would invert a triangle, w is halved until it does not (at
/// last 0: the layer as it was). Uniform layers have no zone: the stack is unchanged.
EndwallReport follow_endwalls(LayerStack& stack, const EndwallOptions& options = {});

/// \brief Checks every field of \p options against its range.
/// \throw InvalidOptionError naming the first field out of range.
void validate(const EndwallOptions& options);

}  // namespace turbo
