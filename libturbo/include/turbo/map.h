#pragma once
/// \file map.h
/// \brief Mapping the source layer's interior nodes to every other layer, so that all layers
/// share the source mesh's topology (Kim & Cizmas 2002, "Mapping").

#include "turbo/stack.h"

#include <string>
#include <vector>

namespace turbo {

/// \brief How interior nodes are placed on the target layers.
enum class MapMethod {
    /// The paper's: six background blocks with structured grids of equal counts on every layer
    /// (background.h); each node keeps its cell and bilinear coordinates. Every target layer
    /// is mapped from the source layer directly, so layers are independent.
    background,
    /// The background mapping, then on every layer the interior vertices around inverted
    /// triangles re-solved as a harmonic map with the source layer's mean-value weights (the
    /// rest of the layer held), the patch grown ring by ring (up to six) while that removes
    /// inverted triangles. Where the background mapping tangles nothing it is unchanged, so
    /// it keeps its exactness for identity and affine changes.
    patched,
    /// Harmonic displacement: the displacement of the boundary nodes (O-grid ring, ribs,
    /// inlet, outlet) from a mapped layer to its neighbour is extended to the interior by a
    /// Laplace solve with the mapped layer's mean-value weights, layer by layer outward from
    /// the source. Exact for affine changes (mean-value weights reproduce linear functions).
    harmonic,
};

/// \brief Options of map_layers.
struct MapOptions {
    MapMethod method = MapMethod::background;  ///< how interior nodes are placed (MapMethod)
    /// The layers to map (set or not); empty: every layer whose interior is unset. Layers not
    /// listed keep what they have.
    std::vector<int> layers;
    int threads = 1;      ///< worker threads, >= 1; the result does not depend on it
    int from_layer = -1;  ///< the layer to map from (-1: the stack's source layer); must be set
    /// \brief Expert tuning: the defaults suit every blade row we mesh.
    struct Tuning {
        int steps = 1;  ///< harmonic: sub-steps per layer, 1 .. 1000 (the boundary moves by parts)
    };
    Tuning tuning;
};

/// \brief What map_layers did, per layer (index = layer).
struct MapReport {
    std::vector<int> inverted;    ///< triangles with tau <= 0 after mapping
    std::vector<double> min_tau;  ///< smallest tau after mapping
    std::vector<int> outside;     ///< interior nodes outside their layer's domain
    std::vector<int> folded;      ///< background method: folded background cells
    std::vector<int> mapped;      ///< layers that were mapped (1) or kept (0)
};

/// \brief Sets the interior nodes of every layer whose interior is unset (or of the layers
/// listed in the options).
/// \throw InvalidInputError if the stack has no source triangulation, the layer to map from
/// is unset or out of range, or the boundary (ring, ribs, inlet, outlet, periodic pairs) is
/// inconsistent between layers; MeshingError if a background block or a linear solve fails.
void map_layers(LayerStack& stack, const MapOptions& options = {}, MapReport* report = nullptr);

/// \brief Checks what mapping needs of a stack (see map_layers). \throw InvalidInputError.
void check_mappable(const LayerStack& stack, int from_layer);

/// \brief Interior vertices of layer k outside the layer's domain (inside the outer boundary,
/// outside the O-grid ring), by the even-odd rule.
int nodes_outside_domain(const LayerStack& stack, int k);

/// \brief Parses "background", "patched" or "harmonic". \throw InvalidInputError for another name.
MapMethod map_method(const std::string& name);

/// \brief "background", "patched" or "harmonic".
const char* map_method_name(MapMethod method);

/// \brief Checks every field of \p options (and of the options it holds) against its range.
/// \throw InvalidOptionError naming the first field out of range.
void validate(const MapOptions& options);

}  // namespace turbo
