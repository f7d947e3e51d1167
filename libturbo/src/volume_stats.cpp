// Size and shape figures of a volume mesh (dihedral angles, scaled Jacobians, wall spacing).

#include "turbo/volume_stats.h"

#include "parallel.h"
#include "turbo/error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>

namespace turbo {

namespace {

// A corner: a node and its three edge neighbours in the cell, right-handed for a valid cell
// (extrude.h's node order).
struct Corner {
    int n, e1, e2, e3;
};
constexpr Corner kTetCorners[] = {{0, 1, 2, 3}, {1, 2, 0, 3}, {2, 0, 1, 3}, {3, 1, 0, 2}};
constexpr Corner kPrismCorners[] = {{0, 1, 2, 3}, {1, 2, 0, 4}, {2, 0, 1, 5}, {3, 5, 4, 0}, {4, 3, 5, 1}, {5, 4, 3, 2}};
constexpr Corner kHexCorners[] = {{0, 1, 3, 4}, {1, 2, 0, 5}, {2, 3, 1, 6}, {3, 0, 2, 7},
                                  {4, 7, 5, 0}, {5, 4, 6, 1}, {6, 5, 7, 2}, {7, 6, 4, 3}};

// The cells' faces as node index lists (-1 ends a triangle).
using Face = std::array<int, 4>;
constexpr Face kTetFaces[] = {{0, 1, 2, -1}, {0, 1, 3, -1}, {0, 2, 3, -1}, {1, 2, 3, -1}};
constexpr Face kPrismFaces[] = {{0, 1, 2, -1}, {3, 4, 5, -1}, {0, 1, 4, 3}, {1, 2, 5, 4}, {2, 0, 3, 5}};
constexpr Face kHexFaces[] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};

template <std::size_t N>
std::pair<const Corner*, std::size_t> corners_of(const Corner (&c)[N]) {
    return {c, N};
}
std::pair<const Corner*, std::size_t> corners(CellType t) {
    switch (t) {
        case CellType::tet:
            return corners_of(kTetCorners);
        case CellType::prism:
            return corners_of(kPrismCorners);
        case CellType::hex:
            break;
    }
    return corners_of(kHexCorners);
}
template <std::size_t N>
std::pair<const Face*, std::size_t> faces_of(const Face (&f)[N]) {
    return {f, N};
}
std::pair<const Face*, std::size_t> faces(CellType t) {
    switch (t) {
        case CellType::tet:
            return faces_of(kTetFaces);
        case CellType::prism:
            return faces_of(kPrismFaces);
        case CellType::hex:
            break;
    }
    return faces_of(kHexFaces);
}

using Key = std::array<NodeId, 4>;  // sorted node ids, -1 first for a triangle
Key key_of(NodeId a, NodeId b, NodeId c, NodeId d = -1) {
    Key k{a, b, c, d};
    std::sort(k.begin(), k.end());
    return k;
}
struct KeyHash {
    std::size_t operator()(const Key& k) const {
        std::size_t h = 1469598103934665603ull;
        for (NodeId v : k) h = (h ^ static_cast<std::size_t>(v)) * 1099511628211ull;
        return h;
    }
};

// An angle between two vectors, kept by its cosine while the extremes are sought (a cosine is a
// few products; the angle, atan2(|a x b|, a . b), is computed once for the extreme found).
struct AngleAt {
    double cos = std::numeric_limits<double>::quiet_NaN();  // NaN: none yet
    Vec3 a = Vec3::Zero(), b = Vec3::Zero();
    bool set() const { return !std::isnan(cos); }
    double degrees() const { return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / std::numbers::pi; }
};
// The cosine of the angle between a and b; 1 (the angle 0, as atan2(0, 0)) if either is zero.
double cosine(const Vec3& a, const Vec3& b) {
    const double d = std::sqrt(a.squaredNorm() * b.squaredNorm());
    return d > 0.0 ? a.dot(b) / d : 1.0;
}
// Keeps (a, b) in `smallest` if its angle is the smallest so far (the largest cosine), in
// `largest` if the largest.
void keep_extremes(const Vec3& a, const Vec3& b, AngleAt& smallest, AngleAt& largest) {
    const double c = cosine(a, b);
    if (!smallest.set() || c > smallest.cos) smallest = {c, a, b};
    if (!largest.set() || c < largest.cos) largest = {c, a, b};
}

struct Part {
    AngleAt dmin, dmax;  // the corners of the smallest and the largest dihedral angle
    double jmin = std::numeric_limits<double>::infinity();
    double volume = 0.0, edge_sum = 0.0;
    std::size_t edges = 0;
};

}  // namespace

VolumeStats volume_stats(const VolumeMesh& vm, int threads) {
    VolumeStats st;
    st.nodes = vm.nodes.size();
    const auto& X = vm.nodes;
    std::size_t cell_tris = 0, cell_quads = 0;
    for (const CellBlock& b : vm.cells) {
        if (b.type == CellType::tet) st.tets += b.size(), cell_tris += 4 * b.size();
        if (b.type == CellType::prism) st.prisms += b.size(), cell_tris += 2 * b.size(), cell_quads += 3 * b.size();
        if (b.type == CellType::hex) st.hexes += b.size(), cell_quads += 6 * b.size();
    }
    std::size_t bnd_tris = 0, bnd_quads = 0;
    for (const PatchFaces& p : vm.patches) {
        bnd_tris += p.triangles.size() / 3;
        bnd_quads += p.quads.size() / 4;
    }
    st.boundary_faces = bnd_tris + bnd_quads;
    st.triangle_faces = (cell_tris + bnd_tris) / 2;
    st.quad_faces = (cell_quads + bnd_quads) / 2;

    // Shape: dihedral angles and scaled Jacobians at every corner.
    Part all;
    double dmin = std::numeric_limits<double>::infinity(), dmax = -std::numeric_limits<double>::infinity();
    for (const CellBlock& b : vm.cells) {
        const auto corner_list = corners(b.type);  // no structured binding: the lambda below captures (clang 14)
        const auto cs = corner_list.first;
        const auto ncs = corner_list.second;
        const double scale = b.type == CellType::tet     ? std::numbers::sqrt2
                             : b.type == CellType::prism ? 2.0 / std::sqrt(3.0)
                                                         : 1.0;
        const std::size_t npc = static_cast<std::size_t>(b.nodes_per_cell()), chunk = 1 << 14;
        const int nchunks = static_cast<int>((b.size() + chunk - 1) / chunk);
        std::vector<Part> parts(static_cast<std::size_t>(nchunks));
        detail::parallel_for(nchunks, threads, [&](int c) {
            Part& p = parts[static_cast<std::size_t>(c)];
            const std::size_t end = std::min(b.size(), (static_cast<std::size_t>(c) + 1) * chunk);
            for (std::size_t i = static_cast<std::size_t>(c) * chunk; i < end; ++i) {
                const NodeId* n = b.nodes.data() + i * npc;
                for (std::size_t k = 0; k < ncs; ++k) {
                    const Corner& q = cs[k];
                    const Vec3& o = X[static_cast<std::size_t>(n[q.n])];
                    const Vec3 e[3] = {X[static_cast<std::size_t>(n[q.e1])] - o,
                                       X[static_cast<std::size_t>(n[q.e2])] - o,
                                       X[static_cast<std::size_t>(n[q.e3])] - o};
                    const double l[3] = {e[0].norm(), e[1].norm(), e[2].norm()};
                    // The corner's three face normals: N[m] = e[m] x e[m + 1].
                    const Vec3 N[3] = {e[0].cross(e[1]), e[1].cross(e[2]), e[2].cross(e[0])};
                    const double j = scale * e[0].dot(N[1]) / (l[0] * l[1] * l[2]);
                    p.jmin = std::min(p.jmin, std::isfinite(j) ? j : 0.0);  // a zero-length edge: degenerate
                    for (int m = 0; m < 3; ++m) {
                        p.edge_sum += l[m];
                        ++p.edges;
                        // Along edge m, the angle between the faces through it and each other edge:
                        // between e[m] x e[m + 1] = N[m] and e[m] x e[m + 2] = -N[m + 2].
                        keep_extremes(N[m], -N[(m + 2) % 3], p.dmin, p.dmax);
                    }
                }
                p.volume += cell_volume(vm, b, i);
            }
        });
        for (const Part& p : parts) {
            if (p.dmin.set()) dmin = std::min(dmin, p.dmin.degrees());
            if (p.dmax.set()) dmax = std::max(dmax, p.dmax.degrees());
            all.jmin = std::min(all.jmin, p.jmin);
            all.volume += p.volume;
            all.edge_sum += p.edge_sum;
            all.edges += p.edges;
        }
    }
    st.min_dihedral = dmin;
    st.max_dihedral = dmax;
    st.min_scaled_jacobian = all.jmin;
    st.volume = all.volume;
    st.mean_edge = all.edges > 0 ? all.edge_sum / static_cast<double>(all.edges) : 0.0;

    // The first cell height at the blade: each blade face found in its cell.
    const PatchFaces& wall = vm.patch(Patch::blade);
    std::vector<char> on_wall(X.size(), 0);
    std::unordered_map<Key, std::size_t, KeyHash> face_index;
    std::vector<Key> wall_faces;
    for (std::size_t t = 0; t + 2 < wall.triangles.size(); t += 3)
        wall_faces.push_back(key_of(wall.triangles[t], wall.triangles[t + 1], wall.triangles[t + 2]));
    for (std::size_t q = 0; q + 3 < wall.quads.size(); q += 4)
        wall_faces.push_back(key_of(wall.quads[q], wall.quads[q + 1], wall.quads[q + 2], wall.quads[q + 3]));
    face_index.reserve(wall_faces.size());
    for (std::size_t f = 0; f < wall_faces.size(); ++f) {
        face_index.emplace(wall_faces[f], f);
        for (NodeId v : wall_faces[f])
            if (v >= 0) on_wall[static_cast<std::size_t>(v)] = 1;
    }
    std::vector<double> height(wall_faces.size(), -1.0), area(wall_faces.size(), 0.0);
    for (const CellBlock& b : vm.cells) {
        const auto face_list = faces(b.type);  // no structured binding: captured below (clang 14)
        const auto fs = face_list.first;
        const auto nfs = face_list.second;
        const std::size_t npc = static_cast<std::size_t>(b.nodes_per_cell());
        for (std::size_t i = 0; i < b.size(); ++i) {
            const NodeId* n = b.nodes.data() + i * npc;
            int touching = 0;
            for (std::size_t k = 0; k < npc; ++k) touching += on_wall[static_cast<std::size_t>(n[k])];
            if (touching < 3) continue;
            for (std::size_t k = 0; k < nfs; ++k) {
                const Face& f = fs[k];
                const Key key =
                    f[3] < 0 ? key_of(n[f[0]], n[f[1]], n[f[2]]) : key_of(n[f[0]], n[f[1]], n[f[2]], n[f[3]]);
                const auto it = face_index.find(key);
                if (it == face_index.end()) continue;
                auto P = [&](int j) -> const Vec3& { return X[static_cast<std::size_t>(n[j])]; };
                const int corners_in_face = f[3] < 0 ? 3 : 4;
                Vec3 centre = Vec3::Zero();
                for (int j = 0; j < corners_in_face; ++j) centre += P(f[static_cast<std::size_t>(j)]);
                centre /= corners_in_face;
                const Vec3 normal = f[3] < 0 ? Vec3((P(f[1]) - P(f[0])).cross(P(f[2]) - P(f[0])))
                                             : Vec3((P(f[2]) - P(f[0])).cross(P(f[3]) - P(f[1])));
                const double nn = normal.norm();
                double h = 0.0;
                int off = 0;
                for (std::size_t j = 0; j < npc; ++j) {
                    if (std::find(f.begin(), f.begin() + corners_in_face, static_cast<int>(j)) !=
                        f.begin() + corners_in_face)
                        continue;
                    h += std::abs((P(static_cast<int>(j)) - centre).dot(normal)) / nn;
                    ++off;
                }
                height[it->second] = h / off;
                area[it->second] = 0.5 * nn;
            }
        }
    }
    st.wall_faces = wall_faces.size();
    if (!wall_faces.empty()) {
        st.wall_min = std::numeric_limits<double>::infinity();
        double sum = 0.0;
        for (std::size_t f = 0; f < wall_faces.size(); ++f) {
            if (height[f] < 0.0)
                throw MeshingError("blade face " + std::to_string(f) + " belongs to no cell of the mesh");
            st.wall_min = std::min(st.wall_min, height[f]);
            st.wall_max = std::max(st.wall_max, height[f]);
            sum += height[f];
            st.blade_area += area[f];
        }
        st.wall_mean = sum / static_cast<double>(wall_faces.size());
    }
    return st;
}

TetEstimate estimate_tets_for_wall_spacing(double volume, double wall_area, double wall, double far, double growth) {
    // A regular tetrahedron of height h has edge h sqrt(3/2) and volume sqrt(3)/8 h^3.
    const double c = std::sqrt(3.0) / 8.0;
    TetEstimate e;
    if (!(wall > 0.0)) return e;
    e.uniform = volume / (c * wall * wall * wall);
    if (!(growth > 1.0) || !(far > wall)) {
        e.graded = e.uniform;
        return e;
    }
    // Where the size reaches `far`; if the passage ends before that, the layer stops at its
    // volume, at the size reached there.
    const double depth = std::min((far - wall) / (growth - 1.0), volume / wall_area);
    const double reached = wall + (growth - 1.0) * depth;
    e.graded = wall_area * (1.0 / (wall * wall) - 1.0 / (reached * reached)) / (2.0 * c * (growth - 1.0)) +
               (volume - wall_area * depth) / (c * far * far * far);
    return e;
}

}  // namespace turbo
