#pragma once
/// \file off_io.h
/// \brief Reading and writing plain OFF polygon meshes (one layer written by turbo-convert, or any mesh).

#include "turbo/geometry.h"

#include <iosfwd>
#include <string>
#include <vector>

namespace turbo {

/// \brief A polygon mesh as read from OFF.
struct PolyMesh {
    std::vector<Vec3> points;
    std::vector<std::vector<int>> faces;
};

/// \brief Reads OFF text ("OFF", counts, points, faces; '#' comments).
/// \throw InvalidInputError naming \p name and the line for a bad header, counts that do not
/// match, non-finite coordinates, out-of-range indices or faces with fewer than 3 vertices.
PolyMesh read_off(std::istream& in, const std::string& name);

/// \brief Writes \p mesh as OFF text, coordinates in the shortest form that reads back to the
/// same doubles (so write -> read -> write gives the same bytes).
void write_off(std::ostream& out, const PolyMesh& mesh);

}  // namespace turbo
