#include "turbo/map.h"

#include "parallel.h"
#include "turbo/background.h"
#include "turbo/error.h"
#include "turbo/quality.h"

#include <Eigen/Sparse>
#include <Eigen/SparseLU>

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

namespace turbo {

namespace {

std::string layer_name(int k) { return "layer " + std::to_string(k); }

// Mean-value weights (Floater 2003): for the edge of halfedge h from vertex v, the weight is
// (tan(a1/2) + tan(a2/2)) / |e|, a1 and a2 the angles at v of the edge's two faces. This
// returns the numerator, from the positions x (one per vertex).
double half_angle_tangents(const TriMesh& m, OpenMesh::HalfedgeHandle h, const std::vector<Vec2>& x) {
    const Vec2 p = x[static_cast<std::size_t>(m.from_vertex_handle(h).idx())];
    const Vec2 e = x[static_cast<std::size_t>(m.to_vertex_handle(h).idx())] - p;
    double tans = 0.0;
    for (const auto hh : {h, m.opposite_halfedge_handle(h)}) {
        if (m.is_boundary(hh)) continue;
        const auto other =
            hh == h ? m.to_vertex_handle(m.next_halfedge_handle(h)) : m.from_vertex_handle(m.prev_halfedge_handle(hh));
        const Vec2 f = x[static_cast<std::size_t>(other.idx())] - p;
        tans += std::tan(0.5 * std::abs(std::atan2(cross(e, f), e.dot(f))));
    }
    return tans;
}

// Harmonic extension of the boundary displacement from layer `from` to layer `to`.
class HarmonicMapper {
public:
    explicit HarmonicMapper(LayerStack& st) : st_(st), m_(st.mesh()) {
        index_.assign(m_.n_vertices(), -1);
        for (const auto v : m_.vertices())
            if (st_.role(v) == VertexRole::interior) index_[static_cast<std::size_t>(v.idx())] = n_++;
    }

    // Moves the interior of `to` from `from`'s interior in `steps` sub-steps, the boundary
    // going a fraction of the way from `from` to `to` each time.
    void map(int from, int to, int steps) const {
        const auto& src = st_.coordinates(from);
        auto& dst = st_.coordinates(to);
        std::vector<Vec2> cur(src.size()), goal(src.size());
        for (std::size_t i = 0; i < src.size(); ++i) cur[i] = Vec2(src[i][0], src[i][1]);
        for (std::size_t i = 0; i < src.size(); ++i) goal[i] = index_[i] >= 0 ? cur[i] : Vec2(dst[i][0], dst[i][1]);
        const std::vector<Vec2> start = cur;
        for (int s = 1; s <= steps; ++s) {
            std::vector<Vec2> target = cur;
            const double f = static_cast<double>(s) / steps;
            for (std::size_t i = 0; i < cur.size(); ++i)
                if (index_[i] < 0) target[i] = s == steps ? goal[i] : (1.0 - f) * start[i] + f * goal[i];
            solve(cur, target, to);
            cur = std::move(target);
        }
        for (std::size_t i = 0; i < cur.size(); ++i)
            if (index_[i] >= 0) dst[i] = OpenMesh::Vec2d(cur[i].x(), cur[i].y());
    }

private:
    // Given positions x (all vertices) and boundary targets in y, sets y's interior to x's
    // interior plus the harmonic extension of the boundary displacement y - x.
    void solve(const std::vector<Vec2>& x, std::vector<Vec2>& y, int to) const {
        std::vector<Eigen::Triplet<double>> t;
        Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n_, 2);
        for (const auto v : m_.vertices()) {
            const int row = index_[static_cast<std::size_t>(v.idx())];
            if (row < 0) continue;
            const Vec2 p = x[static_cast<std::size_t>(v.idx())];
            double diag = 0.0;
            for (const auto h : m_.voh_range(v)) {
                const auto w = m_.to_vertex_handle(h);
                const Vec2 e = x[static_cast<std::size_t>(w.idx())] - p;
                const double len = e.norm();
                // Clamped positive where a face is inverted, so that the system stays solvable.
                const double wgt = len > 0.0 ? std::max(half_angle_tangents(m_, h, x), 1e-12) / len : 0.0;
                diag += wgt;
                const int col = index_[static_cast<std::size_t>(w.idx())];
                if (col >= 0) {
                    t.emplace_back(row, col, -wgt);
                } else {
                    const Vec2 d = y[static_cast<std::size_t>(w.idx())] - x[static_cast<std::size_t>(w.idx())];
                    rhs(row, 0) += wgt * d.x();
                    rhs(row, 1) += wgt * d.y();
                }
            }
            t.emplace_back(row, row, diag);
        }
        Eigen::SparseMatrix<double> A(n_, n_);
        A.setFromTriplets(t.begin(), t.end());
        Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
        lu.analyzePattern(A);
        lu.factorize(A);
        if (lu.info() != Eigen::Success)
            throw MeshingError(layer_name(to) + ": the harmonic mapping system is singular");
        const Eigen::MatrixXd d = lu.solve(rhs);
        if (lu.info() != Eigen::Success || !d.allFinite())
            throw MeshingError(layer_name(to) + ": the harmonic mapping solve failed");
        for (std::size_t i = 0; i < x.size(); ++i) {
            const int row = index_[i];
            if (row >= 0) y[i] = x[i] + Vec2(d(row, 0), d(row, 1));
        }
    }

    LayerStack& st_;
    const TriMesh& m_;
    std::vector<int> index_;
    int n_ = 0;
};

void map_background(LayerStack& st, int from, int threads, const std::vector<int>& targets, std::vector<int>& folded) {
    const BackgroundMesh bg(st, from);
    const auto src_grids = bg.grids(from);
    const BackgroundMesh::Locator locator(bg, src_grids);
    const TriMesh& m = st.mesh();
    std::vector<int> nodes;
    std::vector<BackgroundLocation> where;
    for (const auto v : m.vertices()) {
        if (st.role(v) != VertexRole::interior) continue;
        const Vec2 p = st.point(from, v);
        const auto at = locator.locate(p);
        if (!at)
            throw MeshingError(layer_name(from) + ": interior vertex " + std::to_string(v.idx()) +
                               " lies in no background cell");
        nodes.push_back(v.idx());
        where.push_back(*at);
    }
    const int L = st.layer_count();
    folded.assign(static_cast<std::size_t>(L), 0);
    detail::parallel_for(L, threads, [&](int k) {
        if (!targets[static_cast<std::size_t>(k)]) return;
        const auto g = bg.grids(k);
        folded[static_cast<std::size_t>(k)] = BackgroundMesh::folded_cells(bg, g);
        auto& xy = st.coordinates(k);
        for (std::size_t n = 0; n < nodes.size(); ++n) {
            const Vec2 p = bg.evaluate(g, where[n]);
            xy[static_cast<std::size_t>(nodes[n])] = OpenMesh::Vec2d(p.x(), p.y());
        }
    });
    folded[static_cast<std::size_t>(from)] = BackgroundMesh::folded_cells(bg, src_grids);
}

// Repairs tangles left by a mapping: on layer k, the interior vertices near inverted
// triangles are re-solved as a harmonic map with the source layer's mean-value weights (which
// are positive, the source mesh being valid), the rest of the layer fixed. The patch grows ring
// by ring while that removes inverted triangles; a repair that does not reduce their number is
// not kept.
class PatchRepair {
public:
    PatchRepair(const LayerStack& st, int from) : st_(st), m_(st.mesh()) {
        std::vector<Vec2> x;
        for (const auto& c : st.coordinates(from)) x.emplace_back(c[0], c[1]);
        // Mean-value weights of every interior vertex on the source layer, per outgoing halfedge.
        weight_.assign(m_.n_halfedges(), 0.0);
        for (const auto v : m_.vertices()) {
            if (st.role(v) != VertexRole::interior) continue;
            for (const auto h : m_.voh_range(v)) {
                const Vec2 e =
                    x[static_cast<std::size_t>(m_.to_vertex_handle(h).idx())] - x[static_cast<std::size_t>(v.idx())];
                weight_[static_cast<std::size_t>(h.idx())] = half_angle_tangents(m_, h, x) / e.norm();
            }
        }
    }

    // Repairs one layer's coordinates in place.
    void repair(std::vector<OpenMesh::Vec2d>& xy) const {
        Score best = score(xy);
        for (int rings = 1, tries = 0; !best.inverted.empty() && rings <= max_rings && tries < 200; ++rings, ++tries) {
            std::vector<char> in(m_.n_vertices(), 0);
            for (const auto f : m_.faces())
                if (tau_of(xy, f) <= 0.0)
                    for (const auto v : m_.fv_range(f)) in[static_cast<std::size_t>(v.idx())] = 1;
            for (int r = 0; r < rings; ++r) {
                std::vector<char> next = in;
                for (const auto v : m_.vertices())
                    if (in[static_cast<std::size_t>(v.idx())])
                        for (const auto w : m_.vv_range(v)) next[static_cast<std::size_t>(w.idx())] = 1;
                in = std::move(next);
            }
            std::vector<OpenMesh::Vec2d> trial = xy;
            if (!solve(in, trial)) continue;
            const Score s = score(trial);
            if (s < best) {
                xy = std::move(trial);
                best = s;
                rings = 0;  // start small again around what is left
            }
        }
    }

    static constexpr int max_rings = 6;

private:
    double tau_of(const std::vector<OpenMesh::Vec2d>& xy, OpenMesh::FaceHandle f) const {
        std::array<Vec2, 3> c;
        int i = 0;
        for (const auto v : m_.fv_range(f)) {
            const auto& p = xy[static_cast<std::size_t>(v.idx())];
            c[static_cast<std::size_t>(i++)] = Vec2(p[0], p[1]);
        }
        return tau(c[0], c[1], c[2]);
    }
    // The inverted triangles. A repair is kept only if it leaves a strict subset of them: it
    // removes some and creates none.
    struct Score {
        std::vector<int> inverted;
        bool operator<(const Score& o) const {
            return inverted.size() < o.inverted.size() &&
                   std::includes(o.inverted.begin(), o.inverted.end(), inverted.begin(), inverted.end());
        }
    };
    Score score(const std::vector<OpenMesh::Vec2d>& xy) const {
        Score s;
        for (const auto f : m_.faces())
            if (tau_of(xy, f) <= 0.0) s.inverted.push_back(f.idx());
        return s;
    }
    // Harmonic re-solve of the interior vertices flagged in `in`.
    bool solve(const std::vector<char>& in, std::vector<OpenMesh::Vec2d>& xy) const {
        std::vector<int> index(m_.n_vertices(), -1);
        int n = 0;
        for (const auto v : m_.vertices())
            if (in[static_cast<std::size_t>(v.idx())] && st_.role(v) == VertexRole::interior)
                index[static_cast<std::size_t>(v.idx())] = n++;
        if (n == 0) return false;
        std::vector<Eigen::Triplet<double>> t;
        Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, 2);
        for (const auto v : m_.vertices()) {
            const int row = index[static_cast<std::size_t>(v.idx())];
            if (row < 0) continue;
            double diag = 0.0;
            for (const auto h : m_.voh_range(v)) {
                const double w = weight_[static_cast<std::size_t>(h.idx())];
                const auto u = m_.to_vertex_handle(h);
                diag += w;
                const int col = index[static_cast<std::size_t>(u.idx())];
                if (col >= 0) {
                    t.emplace_back(row, col, -w);
                } else {
                    rhs(row, 0) += w * xy[static_cast<std::size_t>(u.idx())][0];
                    rhs(row, 1) += w * xy[static_cast<std::size_t>(u.idx())][1];
                }
            }
            t.emplace_back(row, row, diag);
        }
        Eigen::SparseMatrix<double> A(n, n);
        A.setFromTriplets(t.begin(), t.end());
        Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
        lu.compute(A);
        if (lu.info() != Eigen::Success) return false;
        const Eigen::MatrixXd x = lu.solve(rhs);
        if (lu.info() != Eigen::Success || !x.allFinite()) return false;
        for (std::size_t i = 0; i < index.size(); ++i)
            if (index[i] >= 0) xy[i] = OpenMesh::Vec2d(x(index[i], 0), x(index[i], 1));
        return true;
    }

    const LayerStack& st_;
    const TriMesh& m_;
    std::vector<double> weight_;
};

}  // namespace

MapMethod map_method(const std::string& name) {
    if (name == "background") return MapMethod::background;
    if (name == "harmonic") return MapMethod::harmonic;
    if (name == "patched") return MapMethod::patched;
    throw InvalidInputError("unknown mapping method '" + name + "' (known: background, patched, harmonic)");
}

const char* map_method_name(MapMethod method) {
    switch (method) {
        case MapMethod::background:
            return "background";
        case MapMethod::patched:
            return "patched";
        case MapMethod::harmonic:
            return "harmonic";
    }
    return "?";
}

void check_mappable(const LayerStack& st, int from) {
    const int L = st.layer_count();
    if (st.mesh().n_faces() == 0) throw InvalidInputError("the stack has no source triangulation");
    if (from < 0 || from >= L)
        throw InvalidInputError("layer " + std::to_string(from) + " does not exist (0 to " + std::to_string(L - 1) +
                                ")");
    if (!st.layer(from).interior_set) throw InvalidInputError(layer_name(from) + " has no interior nodes to map from");
    outer_boundary(st);  // ring, ribs, inlet, outlet in order, with positions on every layer
    const TriMesh& m = st.mesh();
    const double P = st.period();
    for (const auto v : m.vertices()) {
        const VertexRole r = st.role(v);
        if (r == VertexRole::interior) {
            const Vec2 p = st.point(from, v);
            if (!std::isfinite(p.x()) || !std::isfinite(p.y()))
                throw InvalidInputError(layer_name(from) + ": interior vertex " + std::to_string(v.idx()) +
                                        " has no position");
            continue;
        }
        const bool lower = r == VertexRole::periodic_lower, upper = r == VertexRole::periodic_upper;
        if (!lower && !upper && r != VertexRole::corner) continue;
        const int p = st.partner(v);
        const VertexRole want = lower   ? VertexRole::periodic_upper
                                : upper ? VertexRole::periodic_lower
                                        : VertexRole::corner;
        if (p < 0 || p >= static_cast<int>(m.n_vertices()) || st.partner(OpenMesh::VertexHandle(p)) != v.idx() ||
            st.role(OpenMesh::VertexHandle(p)) != want)
            throw InvalidInputError("vertex " + std::to_string(v.idx()) + " (" + role_name(r) +
                                    ") has no matching periodic partner: the ribs are inconsistent");
        for (int k = 0; k < L; ++k) {
            const Vec2 a = st.point(k, v), b = st.point(k, OpenMesh::VertexHandle(p));
            const Vec2 lo = a.y() < b.y() ? a : b, up = a.y() < b.y() ? b : a;
            const double err = (up - lo - Vec2(0.0, P)).cwiseAbs().maxCoeff();
            if (!(err <= 1e-9 * std::max(1.0, std::abs(P))))
                throw InvalidInputError(layer_name(k) + ": periodic vertices " + std::to_string(v.idx()) + " and " +
                                        std::to_string(p) + " are not one pitch apart (off by " +
                                        [&] {
                                            std::ostringstream os;
                                            os << err;
                                            return os.str();
                                        }() +
                                        "): the ribs are inconsistent");
        }
    }
}

namespace {
int outside(const LayerStack& st, int k, const std::vector<int>& loop) {
    std::vector<Vec2> outer, ring;
    for (int v : loop) outer.push_back(st.point(k, OpenMesh::VertexHandle(v)));
    for (int i = 0; i < st.ni(); ++i) ring.push_back(st.point(k, OpenMesh::VertexHandle(i)));
    const PolygonQuery in_outer(std::move(outer)), in_ring(std::move(ring));
    int n = 0;
    for (const auto v : st.mesh().vertices()) {
        if (st.role(v) != VertexRole::interior) continue;
        const Vec2 p = st.point(k, v);
        if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !in_outer.inside(p) || in_ring.inside(p)) ++n;
    }
    return n;
}
}  // namespace

int nodes_outside_domain(const LayerStack& st, int k) { return outside(st, k, outer_boundary(st)); }

void map_layers(LayerStack& st, const MapOptions& o, MapReport* report) {
    const int L = st.layer_count();
    const int from = o.from_layer < 0 ? st.source_layer : o.from_layer;
    validate(o);
    check_mappable(st, from);
    std::vector<int> mapped(static_cast<std::size_t>(L), 0);
    if (o.layers.empty()) {
        for (int k = 0; k < L; ++k) mapped[static_cast<std::size_t>(k)] = st.layer(k).interior_set ? 0 : 1;
    } else {
        for (int k : o.layers) {
            if (k < 0 || k >= L)
                throw InvalidInputError("layer " + std::to_string(k) + " does not exist (0 to " +
                                        std::to_string(L - 1) + ")");
            if (k != from) mapped[static_cast<std::size_t>(k)] = 1;
        }
    }
    std::vector<int> folded(static_cast<std::size_t>(L), 0);
    if (o.method == MapMethod::background || o.method == MapMethod::patched) {
        map_background(st, from, o.threads, mapped, folded);
        if (o.method == MapMethod::patched) {
            const PatchRepair repair(st, from);
            detail::parallel_for(L, o.threads, [&](int k) {
                if (mapped[static_cast<std::size_t>(k)]) repair.repair(st.coordinates(k));
            });
        }
    } else {
        // Outward from `from`, each layer from the nearest mapped or set layer on the way back
        // to `from` (its neighbour when every layer is mapped): upward and downward in parallel.
        const HarmonicMapper mapper(st);
        auto sweep = [&](int dir) {
            int last = from;
            for (int k = from + dir; k >= 0 && k < L; k += dir) {
                if (mapped[static_cast<std::size_t>(k)]) mapper.map(last, k, o.tuning.steps);
                if (mapped[static_cast<std::size_t>(k)] || st.layer(k).interior_set) last = k;
            }
        };
        detail::parallel_for(2, o.threads, [&](int d) { sweep(d == 0 ? 1 : -1); });
    }
    for (int k = 0; k < L; ++k)
        if (mapped[static_cast<std::size_t>(k)]) st.layer(k).interior_set = true;
    if (report) {
        *report = MapReport{};
        report->mapped = mapped;
        report->folded = folded;
        report->inverted.assign(static_cast<std::size_t>(L), 0);
        report->min_tau.assign(static_cast<std::size_t>(L), 0.0);
        report->outside.assign(static_cast<std::size_t>(L), 0);
        for (const LayerQuality& q : stack_quality(st)) {
            report->inverted[static_cast<std::size_t>(q.layer)] = q.inverted;
            report->min_tau[static_cast<std::size_t>(q.layer)] = q.min_tau;
        }
        const std::vector<int> loop = outer_boundary(st);
        detail::parallel_for(L, o.threads, [&](int k) {
            if (st.layer(k).interior_set) report->outside[static_cast<std::size_t>(k)] = outside(st, k, loop);
        });
    }
}

}  // namespace turbo
