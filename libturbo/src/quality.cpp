#include "turbo/quality.h"

#include "angles.h"
#include "parallel.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace turbo {

namespace {
constexpr double rad2deg = 180.0 / 3.14159265358979323846;

}  // namespace

std::array<double, 3> angles_deg(const Vec2& a, const Vec2& b, const Vec2& c) {
    auto at = [](const Vec2& p, const Vec2& q, const Vec2& r) {
        const Vec2 u = q - p, v = r - p;
        return std::abs(std::atan2(cross(u, v), u.dot(v))) * rad2deg;
    };
    return {at(a, b, c), at(b, c, a), at(c, a, b)};
}

std::array<Vec2, 3> face_corners(const LayerStack& stack, int k, OpenMesh::FaceHandle f) {
    const auto& xy = stack.coordinates(k);
    std::array<Vec2, 3> p;
    int i = 0;
    for (const auto v : stack.mesh().fv_range(f)) {
        const auto& c = xy[static_cast<std::size_t>(v.idx())];
        p[static_cast<std::size_t>(i++)] = Vec2(c[0], c[1]);
    }
    return p;
}

std::array<int, 3> face_vertices(const TriMesh& mesh, OpenMesh::FaceHandle f) {
    std::array<int, 3> t{};
    std::size_t i = 0;
    for (const auto v : mesh.fv_range(f)) t[i++] = v.idx();
    return t;
}

std::vector<std::array<int, 3>> lower_rib_nodes(const LayerStack& stack) {
    const TriMesh& mesh = stack.mesh();
    std::vector<std::array<int, 3>> out;
    for (const auto v : mesh.vertices()) {
        if (stack.role(v) != VertexRole::periodic_lower || !mesh.is_boundary(v)) continue;
        for (const auto h : mesh.voh_range(v)) {
            if (!mesh.is_boundary(h)) continue;
            // The domain lies to the left of its boundary edges' interior halfedges, so the
            // boundary halfedge out of v runs against the rib's direction (outlet to inlet).
            const int before = mesh.to_vertex_handle(h).idx();
            const int after = mesh.from_vertex_handle(mesh.prev_halfedge_handle(h)).idx();
            out.push_back({before, v.idx(), after});
            break;
        }
    }
    return out;
}

double turning_deg(const Vec2& a, const Vec2& b, const Vec2& c) {
    const Vec2 e = b - a, f = c - b;
    return std::atan2(std::abs(cross(e, f)), e.dot(f)) * 180.0 / std::numbers::pi;
}

std::vector<LayerQuality> stack_quality(const LayerStack& stack, int threads) {
    const TriMesh& mesh = stack.mesh();
    std::vector<LayerQuality> out(static_cast<std::size_t>(stack.layer_count()));
    std::vector<std::array<int, 3>> tri;
    tri.reserve(mesh.n_faces());
    for (const auto f : mesh.faces()) tri.push_back(face_vertices(mesh, f));
    const std::vector<std::array<int, 3>> rib = lower_rib_nodes(stack);
    detail::parallel_for(stack.layer_count(), threads, [&](int k) {
        LayerQuality& q = out[static_cast<std::size_t>(k)];
        q.layer = k;
        q.span = stack.layer(k).span;
        q.set = stack.layer(k).interior_set;
        q.nodes = static_cast<int>(mesh.n_vertices());
        q.triangles = static_cast<int>(mesh.n_faces());
        q.ogrid = ogrid_quality(stack.layer(k).ogrid);
        const auto& xy = stack.coordinates(k);
        for (const auto v : mesh.vertices()) {
            const int p = stack.partner(v);
            if (p < 0) continue;
            const auto& up = xy[static_cast<std::size_t>(v.idx())];
            const auto& lo = xy[static_cast<std::size_t>(p)];
            if (up[1] < lo[1]) continue;  // each pair once, from its upper vertex
            q.periodic_error =
                std::max({q.periodic_error, std::abs(up[0] - lo[0]), std::abs(up[1] - lo[1] - stack.period())});
        }
        if (q.set) {
            auto xy_at = [&](int v) {
                const auto& p = xy[static_cast<std::size_t>(v)];
                return Vec2(p[0], p[1]);
            };
            for (const auto& r : rib)
                q.rib_turning = std::max(q.rib_turning, turning_deg(xy_at(r[0]), xy_at(r[1]), xy_at(r[2])));
            std::vector<double> taus;
            taus.reserve(mesh.n_faces());
            detail::AngleRange angles;
            for (const auto& f : tri) {
                std::array<Vec2, 3> p;
                for (std::size_t i = 0; i < 3; ++i)
                    p[i] = Vec2(xy[static_cast<std::size_t>(f[i])][0], xy[static_cast<std::size_t>(f[i])][1]);
                const double t = tau(p[0], p[1], p[2]);
                taus.push_back(t);
                if (t <= 0.0) ++q.inverted;
                detail::for_each_corner(p, [&](double x, double d) { angles.add(x, d); });
            }
            q.min_angle = angles.min();
            q.max_angle = angles.max();
            if (!taus.empty()) {
                double sum = 0.0;
                for (double t : taus) sum += t;
                q.mean_tau = sum / static_cast<double>(taus.size());
                q.min_tau = *std::min_element(taus.begin(), taus.end());
                const auto p1 = taus.begin() + static_cast<std::ptrdiff_t>(0.01 * static_cast<double>(taus.size() - 1));
                std::nth_element(taus.begin(), p1, taus.end());  // the value a sort would put there
                q.p1_tau = *p1;
            }
        }
    });
    return out;
}

OverallQuality overall_quality(const LayerStack& stack, int threads) {
    OverallQuality o;
    for (const LayerQuality& q : stack_quality(stack, threads)) {
        if (!q.set) continue;
        o.min_tau = std::min(o.min_tau, q.min_tau);
        o.inverted += q.inverted;
        o.min_angle = std::min(o.min_angle, q.min_angle);
        o.max_angle = std::max(o.max_angle, q.max_angle);
    }
    return o;
}

}  // namespace turbo
