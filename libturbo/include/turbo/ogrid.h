#pragma once
/// \file ogrid.h
/// \brief The structured O-grid around the blade section of one layer.

#include "turbo/blade_surface.h"
#include "turbo/stack.h"

#include <string>
#include <vector>

namespace turbo {

/// \brief How the O-grid's wall nodes are spaced.
enum class WallSpacing {
    automatic,  ///< by the monitor where that O-grid meets ogrid_meets_limits on every layer, else resolved
    monitor,    ///< ogrid_wall_monitor: each layer by a smoothed curvature monitor
    resolved,   ///< ogrid_wall_parameters: edges resolved and spacing graded, the same u on every layer
};

/// \brief O-grid parameters.
struct OGridOptions {
    int ni = 120;                      ///< nodes around the blade, even, 16 .. 100000
    int nj = 10;                       ///< nodes off the wall, wall and ring included, 2 .. 1000; 0: automatic
    double yplus = 0.0;                ///< > 0: the first cell for this y+ (with reynolds) instead of first_cell
    double first_cell = 0.002;         ///< first cell height, > 0: fraction of the chord, or metres
    bool first_cell_absolute = false;  ///< first_cell is in metres
    double growth = 1.2;               ///< height ratio of consecutive cells, [1, 3]
    double reynolds = 0.0;             ///< chord Reynolds number for yplus, [1e3, 1e10]
    /// \brief Expert tuning: the defaults suit every blade row we mesh.
    struct Tuning {
        WallSpacing wall = WallSpacing::automatic;  ///< how the wall nodes are spaced
        double clustering = 1.0;    ///< strength of the curvature clustering of wall nodes, [0, 4] (0: uniform)
        double wall_turn = 12.0;    ///< degrees the wall turns over one wall cell at clustering 1, [1, 90]
        double wall_ratio = 1.2;    ///< largest ratio of neighbouring wall spacings, [1.02, 3]
        double width_factor = 0.3;  ///< O-grid thickness at most this part of the narrowest passage, (0, 0.5]
        double outer_size = 0.9;    ///< outer cell height at most this part of the median wall spacing, (0, 4]
        int smoothing = 20;         ///< normal-smoothing passes per marching step, 0 .. 1000
    };
    Tuning tuning;
};

/// \brief The heights of the O-grid's cells off the wall, in metres, the same on every layer.
struct OGridHeights {
    std::vector<double> h;      ///< nj - 1 heights, wall first
    double outer_growth = 1.0;  ///< height ratio of the outer rows (the requested growth unless capped)
    int outer_from = 0;         ///< first row (index into h) grown by outer_growth
    bool capped = false;        ///< the outer rows' growth was lowered to meet the limits
    double thickness() const;   ///< sum of h
};

/// \brief The first cell as a fraction of the chord for the wall distance \p yplus at the chord
/// Reynolds number \p reynolds: a flat plate's skin friction Cf = (2 log10 Re - 0.65)^-2.3
/// (Schlichting), the friction velocity u_tau = U sqrt(Cf / 2), y / c = y+ / (Re sqrt(Cf / 2)).
/// \p cf receives Cf if not null.
double yplus_first_cell(double yplus, double reynolds, double* cf = nullptr);

/// \brief Plans the heights: geometric from \p first_cell (metres) at the options' growth, over
/// nj - 1 rows, or with nj = 0 over the fewest rows (9 .. 199) whose last reaches half of
/// tuning.outer_size times \p wall_spacing (the median wall spacing, metres). When the O-grid
/// would be thicker than \p max_thickness, or its outer cell higher than tuning.outer_size
/// times \p wall_spacing, the outer two thirds of the rows (if need be all of them) grow by
/// less, the least change that meets both; the outer cell's limit is given up before the
/// thickness'.
/// \throw MeshingError (naming \p where) if even uniform heights of \p first_cell are thicker
/// than \p max_thickness.
OGridHeights plan_ogrid_heights(double first_cell, const OGridOptions& options, double max_thickness,
                                double wall_spacing, const std::string& where);

/// \brief The median spacing of a closed wall, in metres on \p section's surface.
double median_wall_spacing(const LayerSection& section, const std::vector<Vec2>& wall);

/// \brief The parameters u of the wall nodes, one set for every layer so that node i lies at
/// the same u on each: each side (leading edge at i = 0, u = 0; trailing edge at i = ni / 2,
/// u = 1) spaced so that on every section the wall turns by at most tuning.wall_turn /
/// tuning.clustering degrees per cell, no step exceeds 1.5 times the side's mean, and
/// neighbouring steps differ by at most tuning.wall_ratio; where ni is too small for that, the
/// turn per cell is let grow.
/// \throw InvalidOptionError for options out of range.
std::vector<double> ogrid_wall_parameters(const std::vector<const LayerSection*>& sections,
                                          const OGridOptions& options);

/// \brief The wall nodes of \p section at the parameters \p u (from ogrid_wall_parameters).
std::vector<Vec2> ogrid_wall(const LayerSection& section, const std::vector<double>& u);

/// \brief The wall nodes of one layer by a monitor: each side resampled by equidistributing
/// 1 + tuning.clustering sqrt(curvature x side length / 2 pi), averaged over one mean cell.
/// Suits the triangle region best where its O-grid is good (ogrid_meets_limits); resolves
/// small edge circles poorly and lets neighbouring spacings jump by up to about 2.
std::vector<Vec2> ogrid_wall_monitor(const LayerSection& section, const OGridOptions& options);

/// \brief The largest turn of a closed wall at one of its nodes, degrees.
double wall_turn(const std::vector<Vec2>& wall);

/// \brief The narrowest blade-to-blade gap of a layer, in metres: the least distance from a wall
/// node to the neighbouring blade's wall (the nodes shifted by one \p period in theta).
double passage_width(const LayerSection& section, const std::vector<Vec2>& wall, double period);

/// \brief Builds the O-grid of one layer: the wall nodes \p wall (from ogrid_wall) marched off
/// the wall row by row with the heights \p heights (metres, measured on the surface: lengths / r
/// in the (m', theta) plane) along the normals of the chords between neighbours, smoothed the more
/// the farther from the wall and kept pointing out of both edges at each node; rows away from the
/// wall are evened out along the front by at most a tenth of their height.
/// \throw MeshingError naming the layer and quad if a quad folds.
OGridBlock build_ogrid(const LayerSection& section, const std::vector<Vec2>& wall, const OGridHeights& heights,
                       const OGridOptions& options, int layer_index);

/// \brief Builds the O-grid of one layer on its own: the wall spaced as tuning.wall says (for
/// automatic: by the monitor if that O-grid meets the limits, else resolved on this section
/// alone), heights from the first cell (relative to \p chord in metres, unless absolute; or
/// for yplus) as plan_ogrid_heights plans them, with no limit on the thickness.
/// \throw InvalidOptionError for options out of range; MeshingError naming the layer and quad
/// if a quad folds.
OGridBlock build_ogrid(const LayerSection& section, double chord, const OGridOptions& options, int layer_index);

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

/// \brief Whether an O-grid's quads all lie within the limits we hold them to: corner Jacobian
/// ratio >= 0.2 and angles within 20 .. 160 degrees.
bool ogrid_meets_limits(const OGridQuality& quality);

/// \brief Measures every quad (corners counter-clockwise: (i,j), (i+1,j), (i+1,j+1), (i,j+1)
/// mirrored to be positive for a valid block).
OGridQuality ogrid_quality(const OGridBlock& block);

/// \brief Checks every field of \p options (and of the options it holds) against its range.
/// \throw InvalidOptionError naming the first field out of range.
void validate(const OGridOptions& options);

}  // namespace turbo
