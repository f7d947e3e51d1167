#include "turbo/smooth.h"

#include "turbo/error.h"
#include "turbo/quality.h"
#include "turbo/submesh.h"

#include <algorithm>
#include <cmath>

namespace turbo {

namespace {

// Distance from x along the unit direction d to the boundary of the convex polygon k (x inside).
double distance_to_exit(const std::vector<Vec2>& k, const Vec2& x, const Vec2& d) {
    double t = 1e300;
    for (std::size_t i = 0; i < k.size(); ++i) {
        const Vec2 a = k[i], e = k[(i + 1) % k.size()] - a;
        const double den = cross(e, d);
        if (den >= 0.0) continue;  // the ray does not leave through this edge
        t = std::min(t, cross(a - x, e) / cross(d, e));
    }
    return t < 1e300 ? std::max(0.0, t) : 0.0;
}

bool in_kernel(const std::vector<Vec2>& k, const Vec2& x) {
    for (std::size_t i = 0; i < k.size(); ++i)
        if (cross(k[(i + 1) % k.size()] - k[i], x - k[i]) < 0.0) return false;
    return true;
}

}  // namespace

SmoothReport smooth_layer(LayerStack& st, int k, const SmoothOptions& o) {
    if (k < 0 || k >= st.layer_count()) throw InvalidInputError("layer " + std::to_string(k) + " does not exist");
    if (!st.layer(k).interior_set) throw InvalidInputError("layer " + std::to_string(k) + "'s interior nodes are unset");
    const TriMesh& m = st.mesh();
    auto& xy = st.coordinates(k);
    auto P = [&](int v) { return Vec2(xy[static_cast<std::size_t>(v)][0], xy[static_cast<std::size_t>(v)][1]); };
    // Each interior node's ring, counter-clockwise: the far edge (a, b) of each face (v, a, b).
    std::vector<int> nodes;
    std::vector<std::vector<int>> rings;
    for (const auto v : m.vertices()) {
        if (st.role(v) != VertexRole::interior) continue;
        std::vector<std::pair<int, int>> far;
        for (const auto f : m.vf_range(v)) {
            int c[3], i = 0, at = 0;
            for (const auto w : m.fv_range(f)) {
                if (w == v) at = i;
                c[i++] = w.idx();
            }
            far.push_back({c[(at + 1) % 3], c[(at + 2) % 3]});
        }
        std::vector<int> ring{far.front().first};
        for (std::size_t n = 0; n < far.size(); ++n) {
            const auto it = std::find_if(far.begin(), far.end(), [&](const auto& e) { return e.first == ring.back(); });
            if (it == far.end()) break;
            if (n + 1 < far.size()) ring.push_back(it->second);
        }
        if (ring.size() != far.size()) continue;  // not a closed fan: leave the node
        nodes.push_back(v.idx());
        rings.push_back(std::move(ring));
    }
    auto layer_min = [&] {
        double t = 1.0;
        for (const auto f : m.faces()) {
            const auto c = face_corners(st, k, f);
            t = std::min(t, tau(c[0], c[1], c[2]));
        }
        return t;
    };
    SmoothReport rep;
    rep.min_tau_before = layer_min();
    std::vector<Vec2> ring;
    for (int sweep = 0; sweep < o.iterations; ++sweep) {
        double largest = 0.0;
        rep.empty_kernels = 0;
        for (std::size_t n = 0; n < nodes.size(); ++n) {
            ring.clear();
            for (int w : rings[n]) ring.push_back(P(w));
            const Vec2 x = P(nodes[n]);
            const double now = submesh_min_tau(x, ring);
            const double breadth = submesh_breadth(ring);
            Vec2 best = x;
            double best_tau = now;
            auto consider = [&](const Vec2& y) {
                const double t = submesh_min_tau(y, ring);
                if (t > best_tau) {
                    best_tau = t;
                    best = y;
                    return true;
                }
                return false;
            };
            const BoundaryType type = classify_boundary(ring);
            if (type == BoundaryType::convex || type == BoundaryType::star) {
                const std::vector<Vec2> kern = kernel(ring);
                if (kern.empty()) {
                    ++rep.empty_kernels;
                } else {
                    consider(kernel_centroid(kern));  // centroid smoothing
                    const Vec2 g = dual_cell_gradient(best, ring);
                    if (g.squaredNorm() > 0.0 && in_kernel(kern, best)) {
                        const Vec2 d = g.normalized();
                        double step = 0.1 * distance_to_exit(kern, best, d);
                        const Vec2 from = best;
                        for (int t = 0; t < o.trials && step > 0.0; ++t, step *= 0.5)
                            if (consider(from + step * d)) break;
                    }
                }
            } else {
                const CellGradients g = perturbation_gradients(x, ring);
                const Vec2 G = g.gradient[static_cast<std::size_t>(g.worst)];
                double gamma = untangling_step(g, 1e-3 * breadth, 0.1 * breadth);
                for (int t = 0; t < o.trials && gamma > 0.0; ++t, gamma *= 0.5)
                    if (consider(x + gamma * G)) break;
            }
            if (best_tau > now) {
                xy[static_cast<std::size_t>(nodes[n])] = OpenMesh::Vec2d(best.x(), best.y());
                ++rep.moves;
                largest = std::max(largest, (best - x).norm() / std::max(breadth, 1e-300));
            }
        }
        ++rep.sweeps;
        rep.min_tau_per_sweep.push_back(layer_min());
        if (largest <= o.tolerance) break;
    }
    rep.min_tau_after = layer_min();
    return rep;
}

}  // namespace turbo
