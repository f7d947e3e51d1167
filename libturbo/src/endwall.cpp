#include "turbo/endwall.h"

#include "turbo/error.h"
#include "turbo/quality.h"

#include <algorithm>
#include <string>

namespace turbo {

namespace {

bool fixed(VertexRole r) { return r == VertexRole::interface || r == VertexRole::corner; }

// Layer `wall`'s points carried to layer k: each node moved by the displacement of the
// fixed nodes (the O-grid ring, the corners) from layer `wall` to layer k, weighted by
// the inverse square of the distance; inlet and outlet nodes keep layer k's m' (their line).
// Periodic pairs move alike, so they stay one period apart.
std::vector<OpenMesh::Vec2d> carried(const LayerStack& st, int wall, int k) {
    const auto& from = st.coordinates(wall);
    const auto& to = st.coordinates(k);
    std::vector<std::size_t> anchors;
    for (const auto v : st.mesh().vertices())
        if (fixed(st.role(v))) anchors.push_back(static_cast<std::size_t>(v.idx()));
    std::vector<OpenMesh::Vec2d> out = from;
    for (const auto v : st.mesh().vertices()) {
        const auto i = static_cast<std::size_t>(v.idx());
        const VertexRole r = st.role(v);
        if (fixed(r)) {
            out[i] = to[i];
            continue;
        }
        const bool upper = r == VertexRole::periodic_upper;
        const auto at = upper ? static_cast<std::size_t>(st.partner(v)) : i;  // a pair moves by its lower node's
        OpenMesh::Vec2d d(0.0, 0.0);
        double wsum = 0.0;
        for (std::size_t a : anchors) {
            const double w = 1.0 / std::max((from[a] - from[at]).sqrnorm(), 1e-300);
            d += w * (to[a] - from[a]);
            wsum += w;
        }
        out[i] = from[i] + d / wsum;
        if (r == VertexRole::inlet || r == VertexRole::outlet) out[i][0] = to[i][0];
    }
    return out;
}

// Layer k's points blended with weight w toward `mapped`: whether every triangle stays positive.
bool blend(LayerStack& st, int k, const std::vector<OpenMesh::Vec2d>& own, const std::vector<OpenMesh::Vec2d>& mapped,
           double w, const std::vector<std::array<int, 3>>& faces) {
    std::vector<OpenMesh::Vec2d>& xy = st.coordinates(k);
    for (const auto v : st.mesh().vertices())
        if (!fixed(st.role(v))) {
            const auto i = static_cast<std::size_t>(v.idx());
            xy[i] = (1.0 - w) * own[i] + w * mapped[i];
        }
    return std::all_of(faces.begin(), faces.end(), [&](const std::array<int, 3>& t) { return tau(xy, t) > 0.0; });
}

}  // namespace

void validate(const EndwallOptions& o) {
    if (o.threads < 1) throw InvalidOptionError("EndwallOptions::threads", "must be at least 1");
}

EndwallReport follow_endwalls(LayerStack& st, const EndwallOptions& o) {
    validate(o);
    EndwallReport rep;
    const int L = st.layer_count();
    const double uniform = 1.0 / (L - 1);
    std::vector<std::array<int, 3>> faces;
    for (const auto f : st.mesh().faces()) faces.push_back(face_vertices(st.mesh(), f));
    std::vector<char> done(static_cast<std::size_t>(L), 0);
    done.front() = done.back() = 1;
    for (bool hub : {true, false}) {
        const int step = hub ? 1 : -1, wall = hub ? 0 : L - 1;
        for (int k = wall + step; k > 0 && k < L - 1 && !done[static_cast<std::size_t>(k)]; k += step) {
            const double w = 1.0 - std::abs(st.layer(k).span - st.layer(k - step).span) / uniform;
            if (!(w > 1e-9)) break;
            done[static_cast<std::size_t>(k)] = 1;
            const std::vector<OpenMesh::Vec2d> own = st.coordinates(k), carried_in = carried(st, k - step, k);
            double v = w;
            while (v > 1e-3 && !blend(st, k, own, carried_in, v, faces)) v *= 0.5;
            if (!(v > 1e-3)) st.coordinates(k) = own;
            if (v < w) ++rep.reduced;
            rep.layers.push_back(k);
            (hub ? rep.hub_zone : rep.shroud_zone) = std::abs(st.layer(k).span - st.layer(wall).span);
        }
    }
    std::sort(rep.layers.begin(), rep.layers.end());
    return rep;
}

}  // namespace turbo
