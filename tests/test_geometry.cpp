#include "turbo/geometry.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>

using namespace turbo;

TEST(Geometry, SignedAreaAndCentroid) {
    const std::vector<Vec2> square{{0, 0}, {2, 0}, {2, 1}, {0, 1}};
    EXPECT_DOUBLE_EQ(signed_area(square), 2.0);
    std::vector<Vec2> cw(square.rbegin(), square.rend());
    EXPECT_DOUBLE_EQ(signed_area(cw), -2.0);
    const Vec2 c = polygon_centroid(square);
    EXPECT_DOUBLE_EQ(c.x(), 1.0);
    EXPECT_DOUBLE_EQ(c.y(), 0.5);
}

// Each vertex's spacing is the mean of its two edges, the closing edge included.
TEST(Geometry, RingSpacingIsTheMeanOfTheTwoEdges) {
    const std::vector<Vec2> ring{Vec2(0, 0), Vec2(2, 0), Vec2(2, 1), Vec2(0, 1)};
    const std::vector<double> h = ring_spacing(ring);
    ASSERT_EQ(h.size(), 4u);
    for (const double x : h) EXPECT_DOUBLE_EQ(x, 1.5);
    const std::vector<double> tri = ring_spacing({Vec2(0, 0), Vec2(3, 0), Vec2(0, 4)});
    EXPECT_DOUBLE_EQ(tri[0], 3.5);  // edges 4 (closing) and 3
    EXPECT_DOUBLE_EQ(tri[1], 4.0);  // 3 and 5
    EXPECT_DOUBLE_EQ(tri[2], 4.5);  // 5 and 4
    EXPECT_TRUE(ring_spacing({}).empty());
}

TEST(Geometry, SegmentsIntersect) {
    EXPECT_TRUE(segments_intersect({0, 0}, {1, 1}, {0, 1}, {1, 0}));
    EXPECT_FALSE(segments_intersect({0, 0}, {1, 0}, {0, 1}, {1, 1}));
    EXPECT_TRUE(segments_intersect({0, 0}, {1, 0}, {1, 0}, {2, 5}));  // touching
    EXPECT_TRUE(segments_intersect({0, 0}, {2, 0}, {1, 0}, {3, 0}));  // collinear overlap
    EXPECT_FALSE(segments_intersect({0, 0}, {1, 0}, {2, 0}, {3, 0}));
}

TEST(Geometry, SelfIntersection) {
    const std::vector<Vec2> square{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    EXPECT_FALSE(find_self_intersection(square));
    const std::vector<Vec2> bowtie{{0, 0}, {1, 1}, {1, 0}, {0, 1}};
    const auto hit = find_self_intersection(bowtie);
    ASSERT_TRUE(hit);
    EXPECT_EQ(hit->first, 0u);
    EXPECT_EQ(hit->second, 2u);
    // A long loop with a fold far from its start.
    std::vector<Vec2> circle;
    for (int i = 0; i < 500; ++i) circle.emplace_back(std::cos(2 * M_PI * i / 500), std::sin(2 * M_PI * i / 500));
    EXPECT_FALSE(find_self_intersection(circle));
    std::swap(circle[300], circle[302]);
    EXPECT_TRUE(find_self_intersection(circle));
}

// Rings of up to 32 vertices are checked pair by pair, longer ones by a sweep; both must give
// the first intersecting pair (smallest indices). On random rings of 33 to 60 vertices (the
// sweep) the answer equals every pair's, with touching and collinear cases from a coarse grid.
TEST(Geometry, SelfIntersectionSweepEqualsEveryPair) {
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> grid(0, 6);
    int hits = 0;
    for (int trial = 0; trial < 400; ++trial) {
        const std::size_t n = 33 + static_cast<std::size_t>(trial % 28);
        std::vector<Vec2> ring;
        for (std::size_t i = 0; i < n; ++i) {
            const double a = 2 * M_PI * static_cast<double>(i) / static_cast<double>(n);
            // A circle with a few vertices moved onto a coarse grid: crossings, touchings, overlaps.
            ring.emplace_back(10 * std::cos(a), 10 * std::sin(a));
            if (grid(rng) == 0) ring.back() = Vec2(grid(rng) - 3, grid(rng) - 3);
        }
        std::optional<std::pair<std::size_t, std::size_t>> all;
        for (std::size_t i = 0; i < n && !all; ++i)
            for (std::size_t j = i + 2; j < n && !all; ++j)
                if (!(i == 0 && j == n - 1) &&
                    segments_intersect(ring[i], ring[(i + 1) % n], ring[j], ring[(j + 1) % n]))
                    all = std::pair<std::size_t, std::size_t>{i, j};
        ASSERT_EQ(find_self_intersection(ring), all) << "trial " << trial;
        hits += all ? 1 : 0;
    }
    EXPECT_GT(hits, 100);  // the test saw both kinds
    EXPECT_LT(hits, 400);
}

// The distance to a periodic boundary and its image: the least distance to any segment of
// either, for lines that advance in x (searched outward) and lines that do not.
TEST(Geometry, PeriodicPolylineDistanceIsTheNearestSegments) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int checked = 0;
    for (int trial = 0; trial < 400; ++trial) {
        const bool advancing = trial % 4 != 0;
        const int n = 2 + static_cast<int>(u(rng) * 60);
        std::vector<Vec2> line;
        double x = -1.0 + u(rng);
        for (int i = 0; i < n; ++i) {
            // Some segments vertical or of no length; the rest forward (or anywhere).
            const double r = u(rng);
            x += advancing ? (r < 0.1 ? 0.0 : 0.05 * u(rng)) : 0.2 * (u(rng) - 0.5);
            line.emplace_back(x, r < 0.05 && !line.empty() ? line.back().y() : 0.3 * (u(rng) - 0.5));
        }
        const double period = 0.2 + u(rng);
        for (int k = 0; k < 20; ++k) {
            const Vec2 p(-1.5 + 3.0 * u(rng), -1.0 + 2.5 * u(rng));
            double brute = std::numeric_limits<double>::infinity();
            for (std::size_t j = 0; j + 1 < line.size(); ++j)
                brute =
                    std::min({brute, point_segment_distance(p, line[j], line[j + 1]),
                              point_segment_distance(p, line[j] + Vec2(0.0, period), line[j + 1] + Vec2(0.0, period))});
            const double d = periodic_polyline_distance(p, line, period);
            ASSERT_NEAR(d, brute, 1e-12 * (1.0 + brute)) << "trial " << trial << ", point " << k;
            ++checked;
        }
    }
    EXPECT_EQ(checked, 8000);
    EXPECT_TRUE(std::isinf(periodic_polyline_distance(Vec2(0, 0), {Vec2(1, 1)}, 1.0)));
}

TEST(Geometry, FarthestPair) {
    std::vector<Vec2> pts;
    for (int i = 0; i < 100; ++i) pts.emplace_back(3 * std::cos(0.1 * i), std::sin(0.1 * i));
    const auto [a, b] = farthest_pair(pts);
    double best = 0;
    for (const auto& p : pts)
        for (const auto& q : pts) best = std::max(best, (p - q).norm());
    EXPECT_DOUBLE_EQ((pts[a] - pts[b]).norm(), best);
}

TEST(Geometry, PolygonQueryAgreesWithPointInPolygon) {
    // A star with 40 spikes (deeply non-convex), and points on its vertices' heights.
    std::vector<Vec2> star;
    for (int i = 0; i < 80; ++i) {
        const double a = 2.0 * 3.14159265358979323846 * i / 80, r = i % 2 ? 1.0 : 0.35;
        star.emplace_back(r * std::cos(a), r * std::sin(a));
    }
    const PolygonQuery q(star);
    int inside = 0;
    for (int i = 0; i < 4000; ++i) {
        const Vec2 p(-1.2 + 2.4 * ((i * 37) % 4000) / 4000.0, -1.2 + 2.4 * ((i * 91) % 4001) / 4001.0);
        EXPECT_EQ(q.inside(p), point_in_polygon(p, star)) << p.transpose();
        inside += q.inside(p);
    }
    for (const Vec2& v : star) {
        const Vec2 p(0.1, v.y());  // exactly at a vertex's y: the edge rule's tie
        EXPECT_EQ(q.inside(p), point_in_polygon(p, star)) << p.transpose();
    }
    EXPECT_GT(inside, 200);
    EXPECT_FALSE(PolygonQuery({}).inside(Vec2(0, 0)));
}
