#include "turbo/ogrid.h"

#include "turbo/error.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace turbo {

namespace {

constexpr double pi = 3.14159265358979323846;

// Resamples the open polyline `line` to n + 1 nodes (both ends kept) by equidistributing a
// monitor that grows with the square root of the curvature, so nodes cluster at the leading and
// trailing edges and the spacing varies smoothly.
std::vector<Vec2> uniform(const std::vector<Vec2>& line, std::size_t m) {
    std::vector<double> s(line.size(), 0.0);
    for (std::size_t i = 1; i < line.size(); ++i) s[i] = s[i - 1] + (line[i] - line[i - 1]).norm();
    std::vector<Vec2> out(m);
    std::size_t seg = 0;
    for (std::size_t k = 0; k < m; ++k) {
        const double target = s.back() * static_cast<double>(k) / static_cast<double>(m - 1);
        while (seg + 2 < line.size() && s[seg + 1] < target) ++seg;
        const double len = s[seg + 1] - s[seg];
        const double f = len > 0.0 ? std::clamp((target - s[seg]) / len, 0.0, 1.0) : 0.0;
        out[k] = line[seg] + f * (line[seg + 1] - line[seg]);
    }
    out.front() = line.front();
    out.back() = line.back();
    return out;
}

std::vector<Vec2> resample_side(const std::vector<Vec2>& input, int n, double clustering) {
    // Curvature from a uniform resampling: the section's own points may be unevenly spaced,
    // with nearly coincident pairs that would make a raw turning-angle estimate meaningless.
    const std::vector<Vec2> line = uniform(input, std::max<std::size_t>(400, 8 * static_cast<std::size_t>(n)));
    const std::size_t m = line.size();
    std::vector<double> s(m, 0.0);
    for (std::size_t i = 1; i < m; ++i) s[i] = s[i - 1] + (line[i] - line[i - 1]).norm();
    const double L = s.back();
    std::vector<double> kappa(m, 0.0);
    for (std::size_t i = 1; i + 1 < m; ++i) {
        const Vec2 a = line[i] - line[i - 1], b = line[i + 1] - line[i];
        const double turn = std::atan2(cross(a, b), a.dot(b));
        kappa[i] = std::abs(turn) / (0.5 * (a.norm() + b.norm()));
    }
    kappa[0] = kappa[1];
    kappa[m - 1] = kappa[m - 2];
    // Monitor, then smoothed over about one mean cell so that the spacing grades smoothly.
    std::vector<double> w(m);
    for (std::size_t i = 0; i < m; ++i) w[i] = 1.0 + clustering * std::sqrt(kappa[i] * L / (2 * pi));
    const double width = L / n;
    std::vector<double> ws(m);
    for (std::size_t i = 0, lo = 0, hi = 0; i < m; ++i) {
        while (s[i] - s[lo] > width) ++lo;
        while (hi + 1 < m && s[hi + 1] - s[i] <= width) ++hi;
        double sum = 0.0, wsum = 0.0;
        for (std::size_t k = lo; k <= hi; ++k) {
            const double d = 1.0 - std::abs(s[k] - s[i]) / (width * 1.0000001);
            sum += d * w[k];
            wsum += d;
        }
        ws[i] = sum / wsum;
    }
    std::vector<double> cum(m, 0.0);
    for (std::size_t i = 1; i < m; ++i) cum[i] = cum[i - 1] + 0.5 * (ws[i] + ws[i - 1]) * (s[i] - s[i - 1]);
    std::vector<Vec2> out(static_cast<std::size_t>(n) + 1);
    out.front() = line.front();
    out.back() = line.back();
    std::size_t seg = 0;
    for (int k = 1; k < n; ++k) {
        const double target = cum.back() * k / n;
        while (seg + 2 < m && cum[seg + 1] < target) ++seg;
        const double f = (target - cum[seg]) / (cum[seg + 1] - cum[seg]);
        out[static_cast<std::size_t>(k)] = line[seg] + f * (line[seg + 1] - line[seg]);
    }
    return out;
}

// Corner cross products of quad (i, j) in counter-clockwise order (i,j),(i,j+1),(i+1,j+1),(i+1,j).
void quad_corners(const OGridBlock& g, int i, int j, Vec2 p[4]) {
    const int i1 = (i + 1) % g.ni;
    p[0] = g.at(i, j);
    p[1] = g.at(i, j + 1);
    p[2] = g.at(i1, j + 1);
    p[3] = g.at(i1, j);
}

// Cross product of the two edges at corner c of quad p (positive: the corner is valid).
double corner_cross(const Vec2 p[4], int c) { return cross(p[(c + 1) % 4] - p[c], p[(c + 3) % 4] - p[c]); }

}  // namespace

OGridBlock build_ogrid(const LayerSection& section, double chord, const OGridOptions& o, int layer_index) {
    validate(o);
    const LayerSurface& layer = section.surface;
    const double h1 = o.first_cell_absolute ? o.first_cell : o.first_cell * chord;

    // Wall nodes: the two sides, leading edge at i = 0, trailing edge at i = ni / 2.
    const int half = o.ni / 2;
    std::vector<Vec2> side0, side1;
    const std::size_t te = std::lower_bound(section.u.begin(), section.u.end(), 1.0) - section.u.begin();
    for (std::size_t i = 0; i <= te; ++i) side0.push_back(section.points[i]);
    for (std::size_t i = te; i < section.points.size(); ++i) side1.push_back(section.points[i]);
    side1.push_back(section.points.front());
    const std::vector<Vec2> w0 = resample_side(side0, half, o.tuning.clustering);
    const std::vector<Vec2> w1 = resample_side(side1, o.ni - half, o.tuning.clustering);

    OGridBlock g{o.ni, o.nj, std::vector<Vec2>(static_cast<std::size_t>(o.ni * o.nj))};
    for (int i = 0; i < half; ++i) g.at(i, 0) = w0[static_cast<std::size_t>(i)];
    for (int i = half; i < o.ni; ++i) g.at(i, 0) = w1[static_cast<std::size_t>(i - half)];

    const int n = o.ni;
    std::vector<Vec2> normal(static_cast<std::size_t>(n)), tmp(normal.size());
    double height = h1;
    // Marches row j from row j - 1. The normals are those of the chords (i - 1, i + 1),
    // smoothed; with `safe`, any normal that does not point out of both edges at its node (a
    // sharp edge met by unequal spacings: the chord turns the normal past the shorter edge) is
    // replaced by the bisector of the two edges' normals, which always does, and the row is
    // not evened out afterwards.
    auto march = [&](int j, double height, bool safe) {
        for (int i = 0; i < n; ++i) {
            const Vec2 d = g.at((i + 1) % n, j - 1) - g.at((i + n - 1) % n, j - 1);
            normal[static_cast<std::size_t>(i)] = Vec2(d.y(), -d.x()).normalized();
        }
        const int passes = std::min(o.tuning.smoothing, 2 * j);
        for (int pass = 0; pass < passes; ++pass) {
            for (int i = 0; i < n; ++i)
                tmp[static_cast<std::size_t>(i)] =
                    (normal[static_cast<std::size_t>(i)] + 0.25 * (normal[static_cast<std::size_t>((i + n - 1) % n)] +
                                                                   normal[static_cast<std::size_t>((i + 1) % n)]))
                        .normalized();
            normal.swap(tmp);
        }
        if (safe)
            for (int i = 0; i < n; ++i) {
                const Vec2 t1 = (g.at(i, j - 1) - g.at((i + n - 1) % n, j - 1)).normalized();
                const Vec2 t2 = (g.at((i + 1) % n, j - 1) - g.at(i, j - 1)).normalized();
                Vec2& v = normal[static_cast<std::size_t>(i)];
                if (!(cross(t1, v) < 0.0 && cross(t2, v) < 0.0)) {
                    const Vec2 s = t1 + t2;
                    v = Vec2(s.y(), -s.x()).normalized();
                }
            }
        for (int i = 0; i < n; ++i) {
            const Vec2& p = g.at(i, j - 1);
            g.at(i, j) = p + normal[static_cast<std::size_t>(i)] * (height / layer.scale(p.x()));
        }
        // Even out the spacing along the new front (tangential Laplacian), away from the wall;
        // not with `safe`: it would move the nodes off the safe normals.
        if (j >= 2 && !safe) {
            for (int i = 0; i < n; ++i) {
                const Vec2 &a = g.at((i + n - 1) % n, j), &b = g.at((i + 1) % n, j), &p = g.at(i, j);
                const Vec2 t = (b - a).normalized();
                tmp[static_cast<std::size_t>(i)] = p + 0.25 * t * t.dot(a + b - 2.0 * p);
            }
            for (int i = 0; i < n; ++i) g.at(i, j) = tmp[static_cast<std::size_t>(i)];
        }
    };
    // The first quad of row j - 1 with a corner Jacobian <= 0, or -1.
    auto fold = [&](int j) {
        for (int i = 0; i < n; ++i) {
            Vec2 p[4];
            quad_corners(g, i, j - 1, p);
            for (int c = 0; c < 4; ++c)
                if (!(corner_cross(p, c) > 0.0)) return i;
        }
        return -1;
    };
    for (int j = 1; j < o.nj; ++j, height *= o.growth) {
        // Outward normals of the current front (right of the counter-clockwise direction),
        // smoothed more the farther from the wall so that fronts stay untangled at concave
        // sides and fan out evenly round the edges. Every quad of the new row must be valid;
        // a row that folds is marched again with the safe normals (rows that do not fold are
        // exactly as without them).
        march(j, height, false);
        int bad = fold(j);
        if (bad >= 0) {
            march(j, height, true);
            bad = fold(j);
        }
        if (bad >= 0) {
            std::ostringstream os;
            os << "layer " << layer_index << " (span " << layer.span() << "): the O-grid folds at quad i = " << bad
               << ", j = " << j - 1 << " (first cell " << h1 << " m, growth " << o.growth
               << "): reduce --first-cell, --growth or nj";
            throw MeshingError(os.str());
        }
    }
    return g;
}

OGridQuality ogrid_quality(const OGridBlock& g) {
    OGridQuality q;
    q.min_jacobian_ratio = 1e300;
    q.min_angle = 1e300;
    q.max_angle = -1e300;
    for (int j = 0; j + 1 < g.nj; ++j)
        for (int i = 0; i < g.ni; ++i) {
            Vec2 p[4];
            quad_corners(g, i, j, p);
            double jmin = 1e300, jmax = -1e300;
            for (int c = 0; c < 4; ++c) {
                const Vec2 a = p[(c + 1) % 4] - p[c], b = p[(c + 3) % 4] - p[c];
                const double jac = corner_cross(p, c);
                jmin = std::min(jmin, jac);
                jmax = std::max(jmax, jac);
                const double ang = std::atan2(jac, a.dot(b)) * 180.0 / pi;
                q.min_angle = std::min(q.min_angle, ang);
                q.max_angle = std::max(q.max_angle, ang);
            }
            if (jmin <= 0.0) {
                if (q.invalid_quads++ == 0) {
                    q.first_invalid_i = i;
                    q.first_invalid_j = j;
                }
            }
            q.min_jacobian_ratio = std::min(q.min_jacobian_ratio, jmax > 0 ? jmin / jmax : -1.0);
        }
    return q;
}

}  // namespace turbo
