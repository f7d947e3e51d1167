// Extrusion of a stack into prisms and hexahedra (or tetrahedra), its boundary patches and
// periodic pairs.

#include "turbo/extrude.h"

#include "huge_pages.h"
#include "outer_loop.h"
#include "parallel.h"
#include "turbo/error.h"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <unordered_map>

namespace turbo {

const char* patch_name(Patch p) {
    switch (p) {
        case Patch::hub:
            return "hub";
        case Patch::shroud:
            return "shroud";
        case Patch::blade:
            return "blade";
        case Patch::inlet:
            return "inlet";
        case Patch::outlet:
            return "outlet";
        case Patch::periodic_lower:
            return "periodic_lower";
        case Patch::periodic_upper:
            return "periodic_upper";
    }
    return "?";
}

std::size_t VolumeMesh::cell_count() const {
    std::size_t n = 0;
    for (const CellBlock& b : cells) n += b.size();
    return n;
}

std::size_t VolumeMesh::face_count() const {
    std::size_t n = 0;
    for (const PatchFaces& p : patches) n += p.size();
    return n;
}

Vec3 periodic_map(MachineKind kind, double period, const Vec3& p) {
    if (kind == MachineKind::cascade) return {p.x(), p.y() + period, p.z()};
    const double c = std::cos(period), s = std::sin(period);
    return {c * p.x() - s * p.y(), s * p.x() + c * p.y(), p.z()};
}

Vec3 VolumeMesh::periodic_image(const Vec3& p) const { return periodic_map(kind, period, p); }

std::array<double, 16> VolumeMesh::periodic_transform() const {
    if (kind == MachineKind::cascade) return {1, 0, 0, 0, 0, 1, 0, period, 0, 0, 1, 0, 0, 0, 0, 1};
    const double c = std::cos(period), s = std::sin(period);
    return {c, -s, 0, 0, s, c, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
}

namespace {

// The outer boundary loop of the triangle region, counter-clockwise from the inlet's lower
// corner, cut into its four sides.
struct OuterLoop {
    std::vector<int> lower, outlet, upper, inlet;  // each side's vertices, corners included,
                                                   // in loop order
};

OuterLoop outer_loop(const LayerStack& st) {
    std::vector<int> loop = detail::outer_boundary_loop(st);
    const int R = st.source_layer;
    auto P = [&](int v) { return st.point(R, OpenMesh::VertexHandle(v)); };
    std::vector<std::size_t> corners;
    for (std::size_t i = 0; i < loop.size(); ++i)
        if (st.role(OpenMesh::VertexHandle(loop[i])) == VertexRole::corner) corners.push_back(i);
    if (corners.size() != 4)
        throw InvalidInputError("the stack's outer boundary has " + std::to_string(corners.size()) +
                                " corner vertices, not 4");
    // The inlet's lower corner: the smallest m', then the smallest theta.
    std::size_t first = corners[0];
    for (std::size_t c : corners) {
        const Vec2 a = P(loop[c]), b = P(loop[first]);
        if (std::tie(a.x(), a.y()) < std::tie(b.x(), b.y())) first = c;
    }
    // Two corners share the smallest m' up to round-off; of those take the lower one.
    for (std::size_t c : corners) {
        const Vec2 a = P(loop[c]), b = P(loop[first]);
        if (std::abs(a.x() - b.x()) <= 1e-9 * (1.0 + std::abs(b.x())) && a.y() < b.y()) first = c;
    }
    std::rotate(loop.begin(), loop.begin() + static_cast<std::ptrdiff_t>(first), loop.end());
    corners.clear();
    for (std::size_t i = 0; i < loop.size(); ++i)
        if (st.role(OpenMesh::VertexHandle(loop[i])) == VertexRole::corner) corners.push_back(i);
    OuterLoop out;
    std::vector<int>* sides[4] = {&out.lower, &out.outlet, &out.upper, &out.inlet};
    const VertexRole expect[4] = {VertexRole::periodic_lower, VertexRole::outlet, VertexRole::periodic_upper,
                                  VertexRole::inlet};
    const char* names[4] = {"lower periodic", "outlet", "upper periodic", "inlet"};
    for (int s = 0; s < 4; ++s) {
        const std::size_t a = corners[static_cast<std::size_t>(s)];
        const std::size_t b = s == 3 ? loop.size() : corners[static_cast<std::size_t>(s) + 1];
        for (std::size_t i = a; i <= b; ++i) {
            const int v = loop[i % loop.size()];
            sides[s]->push_back(v);
            if (i != a && i != b && st.role(OpenMesh::VertexHandle(v)) != expect[s])
                throw InvalidInputError("vertex " + std::to_string(v) + " (" +
                                        role_name(st.role(OpenMesh::VertexHandle(v))) + ") lies on the " + names[s] +
                                        " side of the outer boundary");
        }
    }
    return out;
}

void push(std::vector<NodeId>& out, std::initializer_list<NodeId> ids) { out.insert(out.end(), ids); }

double orient3(const Vec3& p, const Vec3& q, const Vec3& r, const Vec3& s) { return (q - p).cross(r - p).dot(s - p); }

// The conforming tetrahedral split. Every vertical quad face (an edge (u, v) of the triangle
// or O-grid region on a slab between layers k and k + 1) gets one diagonal, shared by the cells
// on both sides; periodic partners are the same face (a face is named by the lower partners of
// its nodes), so both periodic surfaces split alike. A prism with a corner on two of its
// diagonals splits into 3 tetrahedra; one whose diagonals turn round it, or whose 3 would not
// all be positive, into 8 about its centroid (a new node).
class TetSplit {
public:
    TetSplit(NodeId N, const Vec3* X, std::vector<int> rep, int slabs)
        : N_(N), X_(X), rep_(std::move(rep)), slabs_(static_cast<std::size_t>(slabs)) {}

    void add_prism(const std::array<NodeId, 6>& p, int layer) {
        prisms_.push_back(p);
        layers_.push_back(layer);
    }

    // Initial diagonals (the shorter, in the lower partners' coordinates), then repairs: a face
    // of a prism that does not split into 3 positive tetrahedra is flipped where that mends it
    // and mars no neighbour.
    void decide() {
        number_faces();
        good_.resize(prisms_.size());
        std::array<std::array<NodeId, 4>, 3> t;
        for (std::size_t c = 0; c < prisms_.size(); ++c) good_[c] = split3(c, t);
        for (int pass = 0; pass < 8; ++pass) {
            bool changed = false;
            for (std::size_t c = 0; c < prisms_.size(); ++c) {
                if (good_[c]) continue;
                for (int i = 0; i < 3 && !good_[c]; ++i) {
                    const std::size_t f = prism_faces_[c][static_cast<std::size_t>(i)];
                    bits_[f] ^= 1;
                    bool ok = split3(c, t);
                    std::vector<std::pair<std::size_t, bool>> after;
                    for (const std::int64_t oc : cells_of_face_[f]) {
                        const auto o = static_cast<std::size_t>(oc);
                        if (oc < 0 || o == c) continue;
                        const bool g = split3(o, t);
                        if (good_[o] && !g) ok = false;
                        after.emplace_back(o, g);
                    }
                    if (ok) {
                        good_[c] = true;
                        for (const auto& [o, g] : after) good_[o] = g;
                        changed = true;
                    } else {
                        bits_[f] ^= 1;
                    }
                }
            }
            if (!changed) break;
        }
    }

    // The tetrahedra (4 ids each, layer per tetrahedron); centroids appended to `extra`,
    // numbered from `first_extra`.
    void emit(CellBlock& out, std::vector<Vec3>& extra, NodeId first_extra) const {
        std::array<std::array<NodeId, 4>, 3> t;
        for (std::size_t c = 0; c < prisms_.size(); ++c) {
            const int k = layers_[c];
            if (good_[c]) {
                split3(c, t);
                for (const auto& x : t) push(out.nodes, {x[0], x[1], x[2], x[3]});
                out.layer.insert(out.layer.end(), 3, k);
                continue;
            }
            const auto& p = prisms_[c];
            Vec3 g = Vec3::Zero();
            for (NodeId n : p) g += X_[n] / 6.0;
            const NodeId G = first_extra + static_cast<NodeId>(extra.size());
            extra.push_back(g);
            push(out.nodes, {p[0], p[1], p[2], G});
            push(out.nodes, {p[3], p[5], p[4], G});
            for (int i = 0; i < 3; ++i) {
                const std::size_t j = static_cast<std::size_t>((i + 1) % 3), ii = static_cast<std::size_t>(i);
                const std::array<NodeId, 4> f = {p[ii], p[j], p[j + 3], p[ii + 3]};  // outward
                // Outward triangles (x, y, z) of the face; (x, z, y, G) is positive.
                if (first(prism_faces_[c][ii], f)) {
                    push(out.nodes, {f[0], f[2], f[1], G});
                    push(out.nodes, {f[0], f[3], f[2], G});
                } else {
                    push(out.nodes, {f[0], f[3], f[1], G});
                    push(out.nodes, {f[1], f[3], f[2], G});
                }
            }
            out.layer.insert(out.layer.end(), 8, k);
        }
    }

    // Whether the outward side face (u, v, v', u') splits along f[0] - f[2] (else f[1] - f[3]).
    bool first(const std::array<NodeId, 4>& f) const { return first(face_id(f[0], f[1]), f); }
    // The same for face number `id`.
    bool first(std::size_t id, const std::array<NodeId, 4>& f) const {
        return rep(f[0]) < rep(f[1]) ? bits_[id] != 0 : bits_[id] == 0;  // the diagonal from u's bottom
    }

    std::size_t steiner() const { return static_cast<std::size_t>(std::count(good_.begin(), good_.end(), false)); }

private:
    int rep(NodeId g) const { return rep_[static_cast<std::size_t>(g % N_)]; }
    NodeId rep_node(NodeId g) const { return g - g % N_ + rep(g); }
    // A face is a 2-D edge (named by the lower partners of its ends) on a slab: its number is
    // slab * E + edge, the E 2-D edges numbered as the first slab's prisms meet them (every slab
    // has the same), so a slab's faces lie together.
    std::uint64_t edge_key(NodeId u, NodeId v) const {  // bottom nodes of the face
        auto a = static_cast<std::uint64_t>(rep(u)), b = static_cast<std::uint64_t>(rep(v));
        if (b < a) std::swap(a, b);
        return a * static_cast<std::uint64_t>(N_) + b;
    }
    std::size_t face_id(NodeId u, NodeId v) const {
        const auto it = edges_.find(edge_key(u, v));
        if (it == edges_.end()) throw MeshingError("internal: a quad face of the tetrahedral split is no prism's");
        return static_cast<std::size_t>(u / N_) * E_ + it->second;
    }
    void number_faces() {
        for (std::size_t c = 0; c < prisms_.size() && layers_[c] == layers_[0]; ++c)
            for (std::size_t i = 0; i < 3; ++i)
                edges_.emplace(edge_key(prisms_[c][i], prisms_[c][(i + 1) % 3]), edges_.size());
        E_ = edges_.size();
        bits_.assign(E_ * slabs_, 2);  // 2: not yet decided
        cells_of_face_.assign(E_ * slabs_, {-1, -1});
        prism_faces_.resize(prisms_.size());
        for (std::size_t c = 0; c < prisms_.size(); ++c)
            for (std::size_t i = 0; i < 3; ++i) {
                const NodeId u = prisms_[c][i], v = prisms_[c][(i + 1) % 3];
                const std::size_t f = face_id(u, v);
                prism_faces_[c][i] = f;
                auto& cells = cells_of_face_[f];
                if (cells[1] >= 0) throw MeshingError("internal: a quad face of the tetrahedral split has three cells");
                cells[cells[0] < 0 ? 0 : 1] = static_cast<std::int64_t>(c);
                if (bits_[f] != 2) continue;
                // bit: the diagonal from the bottom of the lower-ranked node; initially the shorter.
                NodeId a = u, b = v;
                if (rep(b) < rep(a)) std::swap(a, b);
                const NodeId ra = rep_node(a), rb = rep_node(b);
                const double d1 = (X_[rb + N_] - X_[ra]).squaredNorm(), d2 = (X_[ra + N_] - X_[rb]).squaredNorm();
                bits_[f] = d1 <= d2 ? 1 : 0;
            }
    }

    // The 3-tetrahedron split of prism c under the current diagonals, and whether it exists
    // with all three positive (floating point; the certificate is decided exactly later).
    bool split3(std::size_t c, std::array<std::array<NodeId, 4>, 3>& t) const {
        const auto& p = prisms_[c];
        std::array<std::pair<NodeId, NodeId>, 3> diag;
        for (int i = 0; i < 3; ++i) {
            const std::size_t ii = static_cast<std::size_t>(i), j = static_cast<std::size_t>((i + 1) % 3);
            const std::array<NodeId, 4> f = {p[ii], p[j], p[j + 3], p[ii + 3]};
            diag[ii] = first(prism_faces_[c][ii], f) ? std::pair{f[0], f[2]} : std::pair{f[1], f[3]};
        }
        auto is_diag = [&](NodeId x, NodeId y) {
            for (const auto& [a, b] : diag)
                if ((a == x && b == y) || (a == y && b == x)) return true;
            return false;
        };
        NodeId hub = -1;  // a node on two diagonals (there are two such, or none)
        for (NodeId g : p) {
            int n = 0;
            for (const auto& [a, b] : diag) n += (a == g) + (b == g);
            if (n == 2 && (hub < 0 || g < hub)) hub = g;
        }
        if (hub < 0) return false;
        std::array<NodeId, 6> q = p;
        if (hub == q[3] || hub == q[4] || hub == q[5])
            q = {q[3], q[5], q[4], q[0], q[2], q[1]};  // upside down, still positive
        while (q[0] != hub) q = {q[1], q[2], q[0], q[4], q[5], q[3]};
        const NodeId a = q[0], b = q[1], cc = q[2], a1 = q[3], b1 = q[4], c1 = q[5];
        t[0] = {a, b1, c1, a1};
        if (is_diag(b, c1)) {
            t[1] = {a, b, cc, c1};
            t[2] = {a, b, c1, b1};
        } else {
            t[1] = {a, b, cc, b1};
            t[2] = {a, b1, cc, c1};
        }
        for (const auto& x : t)
            if (!(orient3(X_[x[0]], X_[x[1]], X_[x[2]], X_[x[3]]) > 0.0)) return false;
        return true;
    }

    NodeId N_;
    const Vec3* X_;
    std::vector<int> rep_;
    std::vector<std::array<NodeId, 6>> prisms_;
    std::vector<int> layers_;
    std::size_t slabs_, E_ = 0;
    std::unordered_map<std::uint64_t, std::size_t> edges_;
    std::vector<char> bits_;                                  // per face
    std::vector<std::array<std::int64_t, 2>> cells_of_face_;  // per face: its prisms (-1: none)
    std::vector<std::array<std::size_t, 3>> prism_faces_;     // per prism: its side faces' numbers
    std::vector<bool> good_;
};

// An outward quad side face split along its diagonal.
void split_side(const TetSplit& d, const std::array<NodeId, 4>& f, std::vector<NodeId>& tris) {
    if (d.first(f)) {
        push(tris, {f[0], f[1], f[2]});
        push(tris, {f[0], f[2], f[3]});
    } else {
        push(tris, {f[0], f[1], f[3]});
        push(tris, {f[1], f[2], f[3]});
    }
}

// The outward side face of a cell whose positive bottom polygon is \p bottom (n nodes, layer k;
// + N on layer k + 1) over the bottom edge {u, v}.
std::array<NodeId, 4> side_face(const NodeId* bottom, int n, NodeId u, NodeId v, NodeId N) {
    for (int i = 0; i < n; ++i) {
        const NodeId a = bottom[i], b = bottom[(i + 1) % n];
        if ((a == u && b == v) || (a == v && b == u)) return {a, b, b + N, a + N};
    }
    throw MeshingError("internal: a boundary edge is not an edge of its cell");
}

// Bottom polygons (of \p np nodes), positively oriented in 3-D: all reversed (the first node
// kept) if most of their cells over every slab are negative.
template <class Polygons>
void orient_by_majority(Polygons& polys, int np, const Vec3* X, NodeId N, int L) {
    long long score = 0;
    for (int k = 0; k + 1 < L; ++k)
        for (const auto& p : polys) {
            const NodeId b = k * N;
            const double s = orient3(X[b + p[0]], X[b + p[1]], X[b + p[np - 1]], X[b + N + p[0]]);
            score += s > 0.0 ? 1 : (s < 0.0 ? -1 : 0);
        }
    if (score < 0)
        for (auto& p : polys) std::reverse(p.begin() + 1, p.end());
}

// The stack's layers, O-grids and ring, checked before anything is built.
void check_extrusion(const LayerStack& st) {
    const TriMesh& m = st.mesh();
    const int L = st.layer_count();
    const int ni = st.ni(), nj = st.nj();
    if (L < 2) throw InvalidInputError("the stack has " + std::to_string(L) + " layer: extrusion needs at least 2");
    if (ni < 3 || nj < 2) throw InvalidInputError("the stack has no O-grid to extrude");
    if (m.n_faces() == 0) throw InvalidInputError("the stack has no triangles");
    for (int k = 0; k < L; ++k) {
        if (!st.layer(k).interior_set)
            throw InvalidInputError("layer " + std::to_string(k) +
                                    "'s interior nodes are unset: map the stack first (turbo-map)");
        const OGridBlock& g = st.layer(k).ogrid;
        if (g.ni != ni || g.nj != nj || g.nodes.size() != static_cast<std::size_t>(ni) * static_cast<std::size_t>(nj))
            throw InvalidInputError("layer " + std::to_string(k) + "'s O-grid is not " + std::to_string(ni) + " x " +
                                    std::to_string(nj));
    }
    for (int i = 0; i < ni; ++i)
        if (i >= static_cast<int>(m.n_vertices()) || st.role(OpenMesh::VertexHandle(i)) != VertexRole::interface)
            throw InvalidInputError("vertex " + std::to_string(i) +
                                    " should lie on the O-grid ring (the stack's first ni vertices)");
}

// extrude's steps on one checked stack; run() is the outline.
class Extruder {
public:
    Extruder(const LayerStack& st, const ExtrudeOptions& o);
    VolumeMesh run();

private:
    // The node of O-grid node (i, j) on a layer: the ring is the stack's first ni vertices.
    NodeId og(int i, int j) const { return j == nj - 1 ? i : n + i + static_cast<NodeId>(ni) * j; }
    void place_nodes();
    void bottom_polygons();
    std::vector<int> representatives() const;
    void add_hexes_and_prisms();
    void add_tets(TetSplit& split, std::vector<Vec3>& extra);
    void add_boundary_faces(const TetSplit& split);
    void add_quad(const TetSplit& split, Patch patch, const std::array<NodeId, 4>& f, bool side);
    std::vector<std::array<NodeId, 4>> side_faces(const std::vector<int>& side) const;
    void add_periodic_pairs();

    const LayerStack& st;
    const ExtrudeOptions& o;
    const TriMesh& m;
    const int L, ni, nj;
    const OuterLoop loop;
    const int n;     // the stack's vertices
    const NodeId N;  // nodes per layer: the vertices, then the O-grid's inner rings
    VolumeMesh vm;
    std::vector<std::array<NodeId, 3>> tri;   // per face
    std::vector<std::array<NodeId, 4>> quad;  // per O-grid cell
};

Extruder::Extruder(const LayerStack& st_, const ExtrudeOptions& o_)
    : st(st_),
      o(o_),
      m(st_.mesh()),
      L(st_.layer_count()),
      ni(st_.ni()),
      nj(st_.nj()),
      loop(outer_loop(st_)),
      n(static_cast<int>(st_.mesh().n_vertices())),
      N(n + static_cast<NodeId>(ni) * (nj - 1)) {}

VolumeMesh Extruder::run() {
    vm.kind = st.meridional().kind();
    vm.period = st.period();
    vm.layers = L;
    vm.nodes_per_layer = N;
    vm.nodes = detail::huge_vector<Vec3>(static_cast<std::size_t>(N * L));
    place_nodes();
    bottom_polygons();
    std::vector<Vec3> extra;  // centroids added by the tetrahedral split
    TetSplit split(N, vm.nodes.data(), representatives(), L - 1);
    if (!o.tets)
        add_hexes_and_prisms();
    else
        add_tets(split, extra);
    add_boundary_faces(split);
    add_periodic_pairs();
    vm.nodes.insert(vm.nodes.end(), extra.begin(), extra.end());
    return std::move(vm);
}

// Nodes, layer by layer; the O-grid ring must be the stack's ring.
void Extruder::place_nodes() {
    detail::parallel_for(L, o.threads, [&](int k) {
        const LayerSurface surf = st.surface(k);
        const OGridBlock& g = st.layer(k).ogrid;
        Vec3* out = vm.nodes.data() + k * N;
        const auto& q = st.coordinates(k);
        for (int v = 0; v < n; ++v)
            out[v] = surf.to_3d(Vec2(q[static_cast<std::size_t>(v)][0], q[static_cast<std::size_t>(v)][1]));
        for (int i = 0; i < ni; ++i) {
            const Vec2 a = g.at(i, nj - 1), b(q[static_cast<std::size_t>(i)][0], q[static_cast<std::size_t>(i)][1]);
            if ((a - b).norm() > 1e-12 * (1.0 + b.norm()))
                throw InvalidInputError("layer " + std::to_string(k) + ": O-grid ring node " + std::to_string(i) +
                                        " is not at stack vertex " + std::to_string(i));
        }
        for (int j = 0; j + 1 < nj; ++j)
            for (int i = 0; i < ni; ++i) out[og(i, j)] = surf.to_3d(g.at(i, j));
        for (NodeId v = 0; v < N; ++v)
            if (!out[v].allFinite())
                throw InvalidInputError("layer " + std::to_string(k) + ": node " + std::to_string(v) +
                                        " has a coordinate that is not finite");
    });
}

// Bottom polygons, positively oriented in 3-D: decided by the majority of each kind of cell
// (the map from (m', theta, layer) to space has one handedness; a cell against the majority
// is an inverted one, reported by the check).
void Extruder::bottom_polygons() {
    const std::size_t F = m.n_faces();
    tri.resize(F);
    for (const auto f : m.faces()) {
        int c = 0;
        for (const auto v : m.fv_range(f))
            tri[static_cast<std::size_t>(f.idx())][static_cast<std::size_t>(c++)] = v.idx();
    }
    quad.resize(static_cast<std::size_t>(ni) * (nj - 1));
    for (int j = 0; j + 1 < nj; ++j)
        for (int i = 0; i < ni; ++i)
            quad[static_cast<std::size_t>(i + ni * j)] = {og(i, j), og((i + 1) % ni, j), og((i + 1) % ni, j + 1),
                                                          og(i, j + 1)};
    const Vec3* X = vm.nodes.data();
    orient_by_majority(tri, 3, X, N, L);
    orient_by_majority(quad, 4, X, N, L);
}

// Per node, the lower of it and its periodic partner.
std::vector<int> Extruder::representatives() const {
    std::vector<int> rep(static_cast<std::size_t>(N));
    for (NodeId v = 0; v < N; ++v) {
        int r = static_cast<int>(v);
        if (v < n) {
            const int p = st.partner(OpenMesh::VertexHandle(static_cast<int>(v)));
            if (p >= 0) r = std::min(r, p);
        }
        rep[static_cast<std::size_t>(v)] = r;
    }
    return rep;
}

void Extruder::add_hexes_and_prisms() {
    const std::size_t Q = quad.size(), F = tri.size();
    CellBlock hex{CellType::hex, {}, {}}, prism{CellType::prism, {}, {}};
    detail::reserve_huge(hex.nodes, 8 * Q * static_cast<std::size_t>(L - 1));
    detail::reserve_huge(prism.nodes, 6 * F * static_cast<std::size_t>(L - 1));
    detail::reserve_huge(hex.layer, Q * static_cast<std::size_t>(L - 1));
    detail::reserve_huge(prism.layer, F * static_cast<std::size_t>(L - 1));
    for (int k = 0; k + 1 < L; ++k) {
        const NodeId b = k * N, t = b + N;
        for (const auto& p : quad) {
            push(hex.nodes, {b + p[0], b + p[1], b + p[2], b + p[3], t + p[0], t + p[1], t + p[2], t + p[3]});
            hex.layer.push_back(k);
        }
        for (const auto& p : tri) {
            push(prism.nodes, {b + p[0], b + p[1], b + p[2], t + p[0], t + p[1], t + p[2]});
            prism.layer.push_back(k);
        }
    }
    vm.cells.push_back(std::move(hex));
    vm.cells.push_back(std::move(prism));
}

void Extruder::add_tets(TetSplit& split, std::vector<Vec3>& extra) {
    const std::size_t Q = quad.size(), F = tri.size();
    for (int k = 0; k + 1 < L; ++k) {
        const NodeId b = k * N, t = b + N;
        for (const auto& p : quad) {
            split.add_prism({b + p[0], b + p[1], b + p[2], t + p[0], t + p[1], t + p[2]}, k);
            split.add_prism({b + p[0], b + p[2], b + p[3], t + p[0], t + p[2], t + p[3]}, k);
        }
        for (const auto& p : tri) split.add_prism({b + p[0], b + p[1], b + p[2], t + p[0], t + p[1], t + p[2]}, k);
    }
    split.decide();
    CellBlock tet{CellType::tet, {}, {}};
    detail::reserve_huge(tet.nodes, 4 * (6 * Q + 3 * F) * static_cast<std::size_t>(L - 1));
    detail::reserve_huge(tet.layer, (6 * Q + 3 * F) * static_cast<std::size_t>(L - 1));
    split.emit(tet, extra, N * L);
    vm.cells.push_back(std::move(tet));
}

// Boundary faces: hub and shroud, then the blade wall (the O-grid's j = 0 edges) and the outer
// sides, slab by slab.
void Extruder::add_boundary_faces(const TetSplit& split) {
    auto& P = vm.patches;
    {
        const NodeId top = (L - 1) * N;
        for (const auto& p : quad) {
            add_quad(split, Patch::hub, {p[0], p[3], p[2], p[1]}, false);
            add_quad(split, Patch::shroud, {top + p[0], top + p[1], top + p[2], top + p[3]}, false);
        }
        for (const auto& p : tri) {
            push(P[static_cast<std::size_t>(Patch::hub)].triangles, {p[0], p[2], p[1]});
            push(P[static_cast<std::size_t>(Patch::shroud)].triangles, {top + p[0], top + p[1], top + p[2]});
        }
    }
    std::vector<std::array<NodeId, 4>> wall;
    for (int i = 0; i < ni; ++i)
        wall.push_back(side_face(quad[static_cast<std::size_t>(i)].data(), 4, og(i, 0), og((i + 1) % ni, 0), N));
    const std::pair<Patch, std::vector<std::array<NodeId, 4>>> sides[] = {
        {Patch::blade, wall},
        {Patch::inlet, side_faces(loop.inlet)},
        {Patch::outlet, side_faces(loop.outlet)},
        {Patch::periodic_lower, side_faces(loop.lower)},
        {Patch::periodic_upper, side_faces(loop.upper)},
    };
    for (const auto& [patch, faces] : sides)
        for (int k = 0; k + 1 < L; ++k)
            for (const auto& f : faces)
                add_quad(split, patch, {f[0] + k * N, f[1] + k * N, f[2] + k * N, f[3] + k * N}, true);
}

// A quad boundary face into \p patch: as it is, or (tetrahedra) as two triangles.
void Extruder::add_quad(const TetSplit& split, Patch patch, const std::array<NodeId, 4>& f, bool side) {
    PatchFaces& pf = vm.patches[static_cast<std::size_t>(patch)];
    if (!o.tets) {
        push(pf.quads, {f[0], f[1], f[2], f[3]});
    } else if (side) {
        split_side(split, f, pf.triangles);
    } else {  // hub or shroud face of a hexahedron: its halving diagonal, f[0] - f[2]
        push(pf.triangles, {f[0], f[1], f[2]});
        push(pf.triangles, {f[0], f[2], f[3]});
    }
}

// The outer sides: each edge's triangle.
std::vector<std::array<NodeId, 4>> Extruder::side_faces(const std::vector<int>& side) const {
    std::vector<std::array<NodeId, 4>> faces;
    for (std::size_t s = 0; s + 1 < side.size(); ++s) {
        const auto h = m.find_halfedge(OpenMesh::VertexHandle(side[s]), OpenMesh::VertexHandle(side[s + 1]));
        if (!h.is_valid()) throw InvalidInputError("internal: the outer boundary loop is broken");
        auto f = m.face_handle(h);
        if (!f.is_valid()) f = m.face_handle(m.opposite_halfedge_handle(h));
        faces.push_back(side_face(tri[static_cast<std::size_t>(f.idx())].data(), 3, side[s], side[s + 1], N));
    }
    return faces;
}

// Periodic pairs: every lower side vertex (corners included) and its partner.
void Extruder::add_periodic_pairs() {
    std::vector<int> lower = loop.lower;
    std::sort(lower.begin(), lower.end());
    for (int v : lower) {
        const int p = st.partner(OpenMesh::VertexHandle(v));
        if (p < 0 || p >= n || st.partner(OpenMesh::VertexHandle(p)) != v)
            throw InvalidInputError("periodic vertex " + std::to_string(v) + " has no partner on the upper side");
        if (std::find(loop.upper.begin(), loop.upper.end(), p) == loop.upper.end())
            throw InvalidInputError("periodic vertex " + std::to_string(v) + "'s partner " + std::to_string(p) +
                                    " is not on the upper side");
    }
    if (loop.lower.size() != loop.upper.size())
        throw InvalidInputError("the periodic sides have " + std::to_string(loop.lower.size()) + " and " +
                                std::to_string(loop.upper.size()) + " vertices");
    for (int k = 0; k < L; ++k)
        for (int v : lower) vm.periodic.emplace_back(k * N + v, k * N + st.partner(OpenMesh::VertexHandle(v)));
}

}  // namespace

VolumeMesh extrude(const LayerStack& st, const ExtrudeOptions& o) {
    validate(o);
    check_extrusion(st);
    return Extruder(st, o).run();
}

}  // namespace turbo
