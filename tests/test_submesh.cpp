#include "turbo/quality.h"
#include "turbo/submesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace turbo;

namespace {

constexpr double pi = 3.14159265358979323846;

std::vector<Vec2> regular(int n, double r = 1.0) {
    std::vector<Vec2> p;
    for (int i = 0; i < n; ++i) p.emplace_back(r * std::cos(2 * pi * i / n), r * std::sin(2 * pi * i / n));
    return p;
}

// Whether x lies inside the convex counter-clockwise polygon k (within tol).
bool in_convex(const std::vector<Vec2>& k, const Vec2& x, double tol) {
    for (std::size_t i = 0; i < k.size(); ++i) {
        const Vec2 d = k[(i + 1) % k.size()] - k[i];
        if (cross(d, x - k[i]) < -tol * d.norm()) return false;
    }
    return !k.empty();
}

double dist_to_polygon(const std::vector<Vec2>& k, const Vec2& x) {
    double d = 1e300;
    for (std::size_t i = 0; i < k.size(); ++i) d = std::min(d, point_segment_distance(x, k[i], k[(i + 1) % k.size()]));
    return d;
}

}  // namespace

TEST(Submesh, ConvexBoundaryIsItsOwnKernel) {
    const std::vector<Vec2> ring = regular(6);
    EXPECT_EQ(classify_boundary(ring), BoundaryType::convex);
    const std::vector<Vec2> k = kernel(ring);
    EXPECT_NEAR(signed_area(k), signed_area(ring), 1e-12);
    EXPECT_LT(kernel_centroid(k).norm(), 1e-12);
    EXPECT_NEAR(submesh_min_tau(Vec2(0, 0), ring), 1.0, 1e-12);  // six equilateral triangles
}

TEST(Submesh, StarBoundaryWithAKernel) {
    // A square with one corner pushed in: one concave corner, the kernel its shadow clipped
    // by the other edges.
    const std::vector<Vec2> ring{Vec2(-1, -1), Vec2(1, -1), Vec2(0.2, 0.2), Vec2(1, 1), Vec2(-1, 1)};
    EXPECT_EQ(classify_boundary(ring), BoundaryType::star);
    const std::vector<Vec2> k = kernel(ring);
    ASSERT_GE(k.size(), 3u);
    EXPECT_GT(signed_area(k), 0.0);
    EXPECT_LT(signed_area(k), signed_area(ring));
    const Vec2 c = kernel_centroid(k);
    EXPECT_GT(submesh_min_tau(c, ring), 0.0);
    // A point inside the boundary but outside the kernel makes a triangle inverted.
    EXPECT_TRUE(point_in_polygon(Vec2(0.5, -0.5), ring));
    EXPECT_FALSE(in_convex(k, Vec2(0.5, -0.5), 0.0));
    EXPECT_LE(submesh_min_tau(Vec2(0.5, -0.5), ring), 0.0);
}

TEST(Submesh, EmptyKernelLikeFigure5b) {
    // A U: two concave corners whose shadows do not meet; no position of the common node
    // makes every triangle positive.
    const std::vector<Vec2> ring{Vec2(0, 0), Vec2(3, 0), Vec2(3, 3), Vec2(2, 3),
                                 Vec2(2, 1), Vec2(1, 1), Vec2(1, 3), Vec2(0, 3)};
    EXPECT_EQ(classify_boundary(ring), BoundaryType::star);
    EXPECT_TRUE(kernel(ring).empty());
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> U(-0.5, 3.5);
    for (int i = 0; i < 2000; ++i) {
        const Vec2 x(U(rng), U(rng));
        EXPECT_LE(submesh_min_tau(x, ring), 0.0) << x.transpose();
    }
}

TEST(Submesh, TangledAndInvertedBoundaries) {
    // A bow tie: edges (0,1)-(2,3) cross.
    EXPECT_EQ(classify_boundary({Vec2(0, 0), Vec2(1, 1), Vec2(1, 0), Vec2(0, 1)}), BoundaryType::tangled);
    // Non-simple by a reflexive turn: a hexagon whose ring goes round twice.
    std::vector<Vec2> twice;
    for (int i = 0; i < 6; ++i) twice.emplace_back(std::cos(4 * pi * i / 6 + 0.1), std::sin(4 * pi * i / 6 + 0.1));
    EXPECT_EQ(classify_boundary(twice), BoundaryType::tangled);
    // Simple but clockwise.
    std::vector<Vec2> cw = regular(7);
    std::reverse(cw.begin(), cw.end());
    EXPECT_EQ(classify_boundary(cw), BoundaryType::inverted);
    EXPECT_TRUE(kernel(cw).empty());
    EXPECT_EQ(classify_boundary({Vec2(0, 0), Vec2(1, 0), Vec2(2, 0)}), BoundaryType::inverted);  // no area
}

TEST(Submesh, KernelIsExactlyWhereEveryTriangleIsPositive) {
    // Random star-shaped rings: a point is in the kernel iff all its triangles are positive
    // (away from the kernel's boundary, where rounding decides).
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> R(0.3, 1.0), U(-1.1, 1.1);
    int nonempty = 0, empty = 0;
    for (int t = 0; t < 300; ++t) {
        const int n = 5 + t % 6;
        std::vector<Vec2> ring;
        for (int i = 0; i < n; ++i) {
            const double a = 2 * pi * (i + 0.3 * (R(rng) - 0.65)) / n, r = R(rng);
            ring.emplace_back(r * std::cos(a), r * std::sin(a));
        }
        const std::vector<Vec2> k = kernel(ring);
        (k.empty() ? empty : nonempty)++;
        for (int s = 0; s < 200; ++s) {
            const Vec2 x(U(rng), U(rng));
            if (!k.empty() && dist_to_polygon(k, x) < 1e-9) continue;
            EXPECT_EQ(in_convex(k, x, 0.0), submesh_min_tau(x, ring) > 0.0) << "ring " << t << " at " << x.transpose();
        }
    }
    EXPECT_GT(nonempty, 200);
}

TEST(Submesh, DivergenceGradientIsExactForALinearField) {
    // Eq. 6 on the dual path of a real submesh, with a linear field sampled at the centroids,
    // against the field's gradient (what finite differences of a linear field give exactly).
    const std::vector<Vec2> ring{Vec2(1, 0.1),     Vec2(0.6, 0.9),   Vec2(-0.5, 0.8),
                                 Vec2(-1.1, -0.2), Vec2(-0.3, -0.9), Vec2(0.8, -0.7)};
    const Vec2 node(0.05, -0.02), a(0.7, -1.3);
    const double b = 0.25;
    std::vector<Vec2> c;
    std::vector<double> v;
    for (std::size_t j = 0; j < ring.size(); ++j) {
        c.push_back((node + ring[j] + ring[(j + 1) % ring.size()]) / 3.0);
        v.push_back(a.dot(c.back()) + b);
    }
    const Vec2 G = divergence_gradient(c, v);
    const double h = 1e-3;
    auto f = [&](const Vec2& x) { return a.dot(x) + b; };
    const Vec2 fd((f(node + Vec2(h, 0)) - f(node)) / h, (f(node + Vec2(0, h)) - f(node)) / h);
    EXPECT_NEAR(G.x(), fd.x(), 1e-12);
    EXPECT_NEAR(G.y(), fd.y(), 1e-12);
    // On tau itself it points uphill: a small step along it raises the smallest tau of an
    // off-centre node of a regular submesh.
    const std::vector<Vec2> hex = regular(6);
    const Vec2 off(0.3, 0.1);
    const Vec2 g = dual_cell_gradient(off, hex);
    EXPECT_GT(submesh_min_tau(off + 0.05 * g.normalized(), hex), submesh_min_tau(off, hex));
}

TEST(Submesh, UntanglingStepImprovesTheWorstCell) {
    // The common node pushed outside its hexagon: a tangled submesh with inverted triangles.
    const std::vector<Vec2> hex = regular(6);
    for (const Vec2& node : {Vec2(1.3, 0.2), Vec2(-0.2, 1.4), Vec2(0.95, 0.0)}) {
        const CellGradients g = perturbation_gradients(node, hex);
        ASSERT_LE(g.tau[static_cast<std::size_t>(g.worst)], submesh_min_tau(node, hex) + 1e-15);
        const double breadth = submesh_breadth(hex);
        const double gamma = untangling_step(g, 1e-3 * breadth, 0.1 * breadth);
        ASSERT_GT(gamma, 0.0);
        const Vec2 moved = node + gamma * g.gradient[static_cast<std::size_t>(g.worst)];
        const std::size_t w = static_cast<std::size_t>(g.worst);
        EXPECT_GT(tau(moved, hex[w], hex[(w + 1) % 6]), g.tau[w]) << node.transpose();
    }
}
