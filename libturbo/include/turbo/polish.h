#pragma once
/// \file polish.h
/// \brief Angle polishing, after smoothing: the interior nodes of triangles whose angles lie
/// outside [min_angle, max_angle] move, one at a time, by a compass search on an angle score,
/// never lowering a layer's min tau. An addition to the paper's steps (Kim & Cizmas 2002): it
/// bounds the triangles' angles, which raising the smallest tau does not aim at directly.

#include "turbo/stack.h"

#include <vector>

namespace turbo {

/// \brief Options of polish_angles.
struct PolishOptions {
    /// Degrees, (0, 60): triangles with a smaller angle are polished. The defaults lie 1 deg
    /// inside the 15 .. 135 deg a mesh is asked to meet, so that it ends there with a margin.
    double min_angle = 16.0;
    double max_angle = 134.0;  ///< degrees, (60, 180): ... or with a larger one
    int threads = 1;           ///< layers in parallel, >= 1 (the result does not depend on it)
    std::vector<int> layers;   ///< these layers (set ones); empty: every set layer
    /// \brief Expert tuning: the defaults suit every blade row we mesh.
    struct Tuning {
        int sweeps = 30;  ///< sweeps over the nodes of such triangles at most, >= 0
    };
    Tuning tuning;
};

/// \brief What polish_angles did, over every set layer.
struct PolishReport {
    int outside_before = 0, outside_after = 0;  ///< triangles with an angle out of the bounds
    int moves = 0;
    double min_angle_before = 180.0, max_angle_before = 0.0;
    double min_angle_after = 180.0, max_angle_after = 0.0;
};

/// \brief Angle polishing, after smoothing: the interior corners of every triangle with an
/// angle out of [min_angle, max_angle] (and their interior neighbours) move, one at a time, by
/// a compass search that raises the smallest angle score of the triangles around them, where
/// a triangle scores min(its smallest angle / min_angle, (180 - its largest) / (180 -
/// max_angle)) (1 = just within the bounds). A move is kept only if that smallest score rises
/// and no triangle around the node falls below min(their min tau, the layer's min tau) in tau,
/// so a layer's min tau never falls and no triangle inverts. Layers are independent.
/// \throw InvalidInputError if the bounds are not 0 < min_angle < 60 < max_angle < 180 or an
/// option is out of range.
PolishReport polish_angles(LayerStack& stack, const PolishOptions& options = {});

/// \brief Checks every field of \p options (and of the options it holds) against its range.
/// \throw InvalidOptionError naming the first field out of range.
void validate(const PolishOptions& options);

}  // namespace turbo
