#include "turbo/quality.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace turbo;

TEST(Tau, HandComputedTriangles) {
    const Vec2 a(0, 0), b(1, 0), c(0.5, std::sqrt(3.0) / 2.0);
    EXPECT_NEAR(tau(a, b, c), 1.0, 1e-15);   // equilateral, counter-clockwise
    EXPECT_NEAR(tau(a, c, b), -1.0, 1e-15);  // the same, inverted
    EXPECT_EQ(tau(a, b, Vec2(2, 0)), 0.0);   // degenerate
    EXPECT_EQ(tau(a, a, a), 0.0);
    // Right isosceles: area 1/2, squared edges 1 + 1 + 2: tau = 2 sqrt(3) (1) / 4.
    EXPECT_NEAR(tau(a, b, Vec2(0, 1)), std::sqrt(3.0) / 2.0, 1e-15);
    EXPECT_LT(tau(a, b, Vec2(0.5, -0.1)), 0.0);
    // Invariant under translation, rotation and scale.
    const double s = 7.5, t = 0.3;
    auto map = [&](const Vec2& p) {
        return Vec2(s * (std::cos(t) * p.x() - std::sin(t) * p.y()) + 3,
                    s * (std::sin(t) * p.x() + std::cos(t) * p.y()) - 2);
    };
    EXPECT_NEAR(tau(map(a), map(b), map(Vec2(0.2, 0.7))), tau(a, b, Vec2(0.2, 0.7)), 1e-14);
}

TEST(Tau, BoundedByOne) {
    for (int i = 0; i < 1000; ++i) {
        const Vec2 c(std::cos(0.37 * i) * (1 + i % 7), std::sin(0.91 * i) * (1 + i % 5));
        const double t = tau(Vec2(0, 0), Vec2(1, 0), c);
        EXPECT_LE(std::abs(t), 1.0 + 1e-15);
    }
}

TEST(Angles, SumTo180) {
    const auto a = angles_deg(Vec2(0, 0), Vec2(3, 0), Vec2(1, 2));
    EXPECT_NEAR(a[0] + a[1] + a[2], 180.0, 1e-12);
    const auto e = angles_deg(Vec2(0, 0), Vec2(1, 0), Vec2(0.5, std::sqrt(3.0) / 2.0));
    for (double x : e) EXPECT_NEAR(x, 60.0, 1e-12);
}
