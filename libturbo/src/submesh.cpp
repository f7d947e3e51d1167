#include "turbo/submesh.h"

#include "turbo/quality.h"

#include <algorithm>
#include <cmath>

namespace turbo {

const char* boundary_type_name(BoundaryType t) {
    switch (t) {
        case BoundaryType::convex:
            return "convex";
        case BoundaryType::star:
            return "star";
        case BoundaryType::tangled:
            return "tangled";
        case BoundaryType::inverted:
            return "inverted";
    }
    return "?";
}

namespace {
// The bounding box of a non-empty ring, as (lower left, upper right).
std::pair<Vec2, Vec2> box(const std::vector<Vec2>& ring) {
    Vec2 lo = ring.front(), hi = ring.front();
    for (const Vec2& p : ring) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    return {lo, hi};
}
double squared_size(const std::vector<Vec2>& ring) {
    const auto [lo, hi] = box(ring);
    return (hi - lo).squaredNorm();
}
}  // namespace

BoundaryType classify_boundary(const std::vector<Vec2>& ring) {
    const std::size_t n = ring.size();
    if (n < 3) return BoundaryType::inverted;  // no area
    if (find_self_intersection(ring)) return BoundaryType::tangled;
    if (!(signed_area(ring) > 0.0)) return BoundaryType::inverted;
    const double eps = 1e-12 * squared_size(ring);
    for (std::size_t i = 0; i < n; ++i) {
        const Vec2& a = ring[(i + n - 1) % n];
        const Vec2& b = ring[i];
        const Vec2& c = ring[(i + 1) % n];
        if (cross(b - a, c - b) < -eps) return BoundaryType::star;
    }
    return BoundaryType::convex;
}

std::vector<Vec2> kernel(const std::vector<Vec2>& ring) {
    std::vector<Vec2> poly, scratch;
    kernel(ring, poly, scratch);
    return poly;
}

void kernel(const std::vector<Vec2>& ring, std::vector<Vec2>& poly, std::vector<Vec2>& next) {
    poly.clear();
    const std::size_t n = ring.size();
    if (n < 3) return;
    const auto [lo, hi] = box(ring);
    poly.push_back(lo);
    poly.push_back(Vec2(hi.x(), lo.y()));
    poly.push_back(hi);
    poly.push_back(Vec2(lo.x(), hi.y()));
    thread_local std::vector<double> side;  // per polygon vertex: which side of the edge
    for (std::size_t e = 0; e < n && !poly.empty(); ++e) {
        const Vec2 a = ring[e], d = ring[(e + 1) % n] - a;
        if (d.squaredNorm() == 0.0) continue;
        const std::size_t m = poly.size();
        side.resize(m);
        bool all_in = true;
        for (std::size_t i = 0; i < m; ++i) {
            side[i] = cross(d, poly[i] - a);
            all_in = all_in && side[i] >= 0.0;
        }
        if (all_in) continue;  // nothing to cut: the clip would give the same polygon
        next.clear();
        for (std::size_t i = 0; i < m; ++i) {
            const Vec2& p = poly[i];
            const Vec2& q = poly[(i + 1) % m];
            const double dp = side[i], dq = side[(i + 1) % m];
            if (dp >= 0.0) next.push_back(p);
            if ((dp > 0.0 && dq < 0.0) || (dp < 0.0 && dq > 0.0)) next.push_back(p + (q - p) * (dp / (dp - dq)));
        }
        poly.swap(next);
        if (poly.size() < 3) poly.clear();
    }
    // No interior: the common node has nowhere to make every triangle positive.
    if (poly.size() < 3 || !(signed_area(poly) > 1e-14 * squared_size(ring))) poly.clear();
}

Vec2 kernel_centroid(const std::vector<Vec2>& k) {
    if (k.size() >= 3 && signed_area(k) > 0.0) return polygon_centroid(k);
    Vec2 s(0.0, 0.0);
    for (const Vec2& p : k) s += p;
    return k.empty() ? s : Vec2(s / static_cast<double>(k.size()));
}

double submesh_min_tau(const Vec2& node, const std::vector<Vec2>& ring) {
    double t = 1.0;
    for (std::size_t i = 0; i < ring.size(); ++i) t = std::min(t, tau(node, ring[i], ring[(i + 1) % ring.size()]));
    return t;
}

Vec2 divergence_gradient(const std::vector<Vec2>& c, const std::vector<double>& values) {
    const std::size_t m = c.size();
    if (m < 3 || values.size() != m) return Vec2(0.0, 0.0);
    const double area = signed_area(c);
    if (!(area > 0.0)) return Vec2(0.0, 0.0);
    Vec2 flux(0.0, 0.0);
    for (std::size_t j = 0; j < m; ++j) {
        const std::size_t k = (j + 1) % m;
        const Vec2 d = c[k] - c[j];
        flux += 0.5 * (values[j] + values[k]) * Vec2(d.y(), -d.x());  // outward normal x length
    }
    return flux / area;
}

Vec2 dual_cell_gradient(const Vec2& node, const std::vector<Vec2>& ring) {
    const std::size_t m = ring.size();
    // Reused per thread: the smoother calls this once per node visit.
    thread_local std::vector<Vec2> c;
    thread_local std::vector<double> t;
    c.resize(m);
    t.resize(m);
    for (std::size_t j = 0; j < m; ++j) {
        const Vec2& a = ring[j];
        const Vec2& b = ring[(j + 1) % m];
        c[j] = (node + a + b) / 3.0;
        t[j] = tau(node, a, b);
    }
    return divergence_gradient(c, t);
}

double submesh_breadth(const std::vector<Vec2>& ring) {
    if (ring.empty()) return 0.0;
    const auto [lo, hi] = box(ring);
    return (hi - lo).maxCoeff();
}

CellGradients perturbation_gradients(const Vec2& node, const std::vector<Vec2>& ring) {
    const std::size_t m = ring.size();
    CellGradients g;
    g.tau.resize(m);
    g.gradient.resize(m);
    const double h = 0.01 * submesh_breadth(ring);
    for (std::size_t j = 0; j < m; ++j) {
        const Vec2& a = ring[j];
        const Vec2& b = ring[(j + 1) % m];
        const double t = tau(node, a, b);
        g.tau[j] = t;
        g.gradient[j] = h > 0.0
                            ? Vec2((tau(node + Vec2(h, 0.0), a, b) - t) / h, (tau(node + Vec2(0.0, h), a, b) - t) / h)
                            : Vec2(0.0, 0.0);
        if (t < g.tau[static_cast<std::size_t>(g.worst)]) g.worst = static_cast<int>(j);
    }
    return g;
}

double untangling_step(const CellGradients& g, double min_move, double free_move) {
    if (g.tau.empty()) return 0.0;
    const std::size_t w = static_cast<std::size_t>(g.worst);
    const Vec2 G = g.gradient[w];
    const double gg = G.squaredNorm();
    if (!(gg > 0.0)) return 0.0;
    std::vector<double> gammas;
    for (std::size_t j = 0; j < g.tau.size(); ++j) {
        if (j == w) continue;
        const double ggj = G.dot(g.gradient[j]);
        if (ggj < 0.0) gammas.push_back((g.tau[j] - g.tau[w]) / (gg - ggj));
    }
    std::sort(gammas.begin(), gammas.end());
    const double norm = std::sqrt(gg);
    for (double gamma : gammas)
        if (gamma * norm >= min_move) return gamma;
    return free_move / norm;
}

}  // namespace turbo
