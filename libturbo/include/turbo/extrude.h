#pragma once
/// \file extrude.h
/// \brief The 3-D hybrid mesh of a stack: consecutive layers' twin nodes joined, so that every
/// triangle column gives prisms and every O-grid quad column hexahedra (or, with `tets`, both
/// split into tetrahedra conformingly), with its boundary patches and periodic node pairs
/// (volume_mesh.h).

#include "turbo/stack.h"
#include "turbo/volume_mesh.h"

namespace turbo {

/// \brief Extrusion options.
struct ExtrudeOptions {
    bool tets = false;  ///< split every cell into tetrahedra conformingly (see extrude)
    int threads = 1;    ///< for the validity check, >= 1
};

/// \brief Builds the volume mesh of \p stack (every layer must be set).
///
/// With ExtrudeOptions::tets every cell is split into tetrahedra conformingly. Hexahedra are
/// first halved into two prisms along the diagonal through their O-grid corners (i, j) and
/// (i + 1, j + 1), the same on every layer. Each quad side face is split along its shorter
/// diagonal (ties: the one through the smallest node; periodic partners measured and ranked by
/// the lower one, so both periodic surfaces split alike). One diagonal per face, so the two
/// cells sharing it agree; where a prism would not split into 3 positive tetrahedra, a diagonal
/// of one of its faces is flipped if that mends it and mars no neighbour. A prism then gives 3
/// tetrahedra where a corner carries two of its diagonals and all three are positive, otherwise
/// 8 about a new node at its centroid (numbered after the layers' nodes).
/// \throw InvalidInputError for a stack without an O-grid, unset layers, a coordinate that is
/// not finite, or an outer boundary that is not one loop of inlet, periodic and outlet edges.
VolumeMesh extrude(const LayerStack& stack, const ExtrudeOptions& options = {});

/// \brief Checks every field of \p options that has a range.
/// \throw InvalidOptionError naming the first field out of range.
void validate(const ExtrudeOptions& options);

}  // namespace turbo
