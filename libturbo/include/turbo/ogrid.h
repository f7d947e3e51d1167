#pragma once
/// \file ogrid.h
/// \brief The structured O-grid around the blade section of one layer.

#include "turbo/blade_surface.h"
#include "turbo/stack.h"

namespace turbo {

/// \brief O-grid parameters.
struct OGridOptions {
    int ni = 120;                      ///< nodes around the blade, even, 16 .. 100000
    int nj = 10;                       ///< nodes off the wall, wall and ring included, 2 .. 1000
    double first_cell = 0.002;         ///< first cell height, > 0: fraction of the chord, or metres
    bool first_cell_absolute = false;  ///< first_cell is in metres
    double growth = 1.2;               ///< height ratio of consecutive cells, [1, 3]
    /// \brief Expert tuning: the defaults suit every blade row we mesh.
    struct Tuning {
        double clustering = 1.0;  ///< strength of the curvature clustering of wall nodes (0: uniform)
        int smoothing = 20;       ///< normal-smoothing passes per marching step
    };
    Tuning tuning;
};

/// \brief Quality of an O-grid block: corner Jacobians and angles of its quads.
struct OGridQuality {
    double min_jacobian_ratio = 0.0;          ///< min over quads of (min corner cross / max corner cross)
    double min_angle = 0.0, max_angle = 0.0;  ///< degrees, over all quad corners
    int invalid_quads = 0;                    ///< quads with a corner Jacobian <= 0
    int first_invalid_i = -1, first_invalid_j = -1;
};

/// \brief Builds the O-grid of one layer around \p section: wall nodes resampled with
/// clustering from curvature (the leading edge at i = 0, the trailing edge at i = ni/2), then
/// marched off the wall along smoothed normals with geometric heights, sizes measured on the
/// surface (lengths / r in the (m', theta) plane).
/// \param chord the section's chord in metres (for relative first-cell heights).
/// \throw InvalidInputError for options out of range; MeshingError naming the layer and quad
/// if a quad folds.
OGridBlock build_ogrid(const LayerSection& section, double chord, const OGridOptions& options, int layer_index);

/// \brief Measures every quad (corners counter-clockwise: (i,j), (i+1,j), (i+1,j+1), (i,j+1)
/// mirrored to be positive for a valid block).
OGridQuality ogrid_quality(const OGridBlock& block);

/// \brief Checks every field of \p options (and of the options it holds) against its range.
/// \throw InvalidOptionError naming the first field out of range.
void validate(const OGridOptions& options);

}  // namespace turbo
