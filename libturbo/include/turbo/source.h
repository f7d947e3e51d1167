#pragma once
/// \file source.h
/// \brief Building a stack from a blade: per layer the O-grid and the boundary ribs (inlet,
/// outlet, periodic pair), and on the source layer the Delaunay source mesh.

#include "turbo/blade_surface.h"
#include "turbo/ogrid.h"
#include "turbo/stack.h"

#include <optional>
#include <string>
#include <vector>

namespace turbo {

/// \brief Options of build_source; defaults are the paper's resolution.
struct SourceOptions {
    int layers = 51;               ///< number of layers, hub and shroud included, 2 .. 100000
    int source_nodes = 480;        ///< source mesh's target node count, ring excluded, 10 .. 1e8
    OGridOptions ogrid;            ///< every layer's O-grid (120 x 10 nodes)
    std::optional<double> inlet;   ///< axial position of the inlet, metres (z; x for cascades)
    std::optional<double> outlet;  ///< axial position of the outlet, metres
    double cluster = 0.0;          ///< first layer spacing at both endwalls (0: uniform)
    int threads = 1;               ///< layers prepared in parallel, >= 1 (the result is the same)
    /// \brief Expert tuning: the defaults suit every blade row we mesh.
    struct Tuning {
        /// Span fraction of the source layer (the nearest layer), [0, 1]: mid-span by default, whose
        /// topology is the compromise between the hub's and the tip's shapes of the passage.
        double source_span = 0.5;
        /// The periodic ribs leave the leading and trailing edges along the camber-line angles,
        /// limited to this many degrees from the axial direction, (0, 80], so that they meet the
        /// inlet and outlet at no less than 90 minus this angle.
        double periodic_angle_limit = 10.0;
        /// The ribs' theta(m') is smoothed by a Gaussian this many times the blade's extent in m'
        /// wide, [0, 2] (rounding the kinks where the camber line meets the straight parts; less where
        /// the O-grid would reach a rib); 0: the camber line itself.
        double rib_smoothing = 0.4;
        double grading = 0.8;     ///< growth rate of the triangle size away from the O-grid, (0, 2]
        double min_angle = 25.0;  ///< source triangles' refinement angle bound, degrees, (0, 30]
    };
    Tuning tuning;
};

/// \brief What build_source decided and measured, for the tool to report.
struct SourceReport {
    std::vector<std::string> notes;    ///< defaults moved, targets missed: one line each
    double inlet = 0.0, outlet = 0.0;  ///< axial positions used, metres
    int source_layer = 0;
    int source_nodes = 0;  ///< nodes of the source mesh, O-grid ring excluded
    int triangles = 0;
    double min_angle = 0.0, max_angle = 0.0;  ///< over the source mesh, degrees
    double min_tau = 0.0;
    /// O-grid quads over all layers: smallest and largest corner angle (degrees) and the
    /// smallest ratio of corner Jacobians.
    double ogrid_min_angle = 0.0, ogrid_max_angle = 0.0, ogrid_min_jacobian_ratio = 0.0;
    /// O-grid rows: the first cell and the thickness (metres), the outer rows' growth, and the
    /// narrowest blade-to-blade gap over the layers (metres) with its layer.
    double ogrid_first_cell = 0.0, ogrid_thickness = 0.0, ogrid_outer_growth = 1.0;
    double passage_width = 0.0;
    int passage_width_layer = -1;
    /// The largest turn of the wall at one wall node, over the layers (degrees), and how the
    /// wall nodes were spaced: "monitor" or "resolved" (see WallSpacing).
    double ogrid_wall_turn = 0.0;
    std::string ogrid_wall;
    /// The room the O-grid leaves: over the layers and the nodes of its outer ring, the smallest
    /// ratio of a node's distance to the nearer periodic rib to that node's distance on the
    /// source layer (1 if no layer's is smaller); its layer, its ring node (the vertex index)
    /// and that distance (in m', theta). Mapping squeezes the source triangles between by about
    /// this ratio; below 1/3 a note says so.
    double ogrid_squeeze = 1.0;
    int ogrid_squeeze_layer = -1, ogrid_squeeze_node = -1;
    double ogrid_squeeze_gap = 0.0;
};

/// \brief Builds the stack. Layers other than the source layer get their O-grid and ribs; their
/// interior vertices are unset until mapping.
/// \throw InvalidInputError for options out of range or an inlet/outlet that cuts the blade;
/// MeshingError naming the layer if the O-grid folds or does not fit in the passage, or the
/// source mesh has an inverted triangle.
LayerStack build_source(const BladeSurface& blade, const SourceOptions& options, SourceReport* report = nullptr);

/// \brief Checks every field of \p options (and of the options it holds) against its range.
/// \throw InvalidOptionError naming the first field out of range.
void validate(const SourceOptions& options);

}  // namespace turbo
