#pragma once
/// \file off_io.h
/// \brief Reading plain OFF polygon meshes (one layer written by turbo-convert, or any mesh).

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

}  // namespace turbo
