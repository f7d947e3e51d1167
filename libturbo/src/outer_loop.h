#pragma once
// Internal: the outer boundary loop of a stack's triangle region.

#include "turbo/error.h"
#include "turbo/geometry.h"
#include "turbo/stack.h"

#include <algorithm>
#include <vector>

namespace turbo::detail {

// The vertices of the outer boundary (inlet, periodic ribs, outlet), counter-clockwise on the
// source layer, starting at a corner vertex.
// \throw InvalidInputError if the boundary has no corner or is not one closed loop.
inline std::vector<int> outer_boundary_loop(const LayerStack& st) {
    const TriMesh& m = st.mesh();
    OpenMesh::HalfedgeHandle start;
    for (const auto h : m.halfedges())
        if (m.is_boundary(h) && st.role(m.from_vertex_handle(h)) == VertexRole::corner) {
            start = h;
            break;
        }
    if (!start.is_valid()) throw InvalidInputError("the stack's outer boundary has no corner vertex");
    std::vector<int> loop;
    for (auto h = start;;) {
        loop.push_back(m.from_vertex_handle(h).idx());
        h = m.next_halfedge_handle(h);
        if (h == start) break;
        if (loop.size() > m.n_vertices()) throw InvalidInputError("the stack's outer boundary is not a closed loop");
    }
    std::vector<Vec2> poly;
    for (int v : loop) poly.push_back(st.point(st.source_layer, OpenMesh::VertexHandle(v)));
    if (signed_area(poly) < 0.0) std::reverse(loop.begin(), loop.end());
    return loop;
}

}  // namespace turbo::detail
