#include "turbo/ogrid.h"

#include "turbo/error.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace turbo {

namespace {

constexpr double pi = 3.14159265358979323846;

// The open polyline `line` resampled to m points evenly spaced along it (both ends kept).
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

// Resamples the open polyline `input` to n + 1 nodes (both ends kept) by equidistributing a
// monitor that grows with the square root of the curvature, so nodes cluster at the leading and
// trailing edges and the spacing varies smoothly.
std::vector<Vec2> resample_by_monitor(const std::vector<Vec2>& input, int n, double clustering) {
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

// One side of a section (u from u0 to u0 + 1) with the arc length at each of its points;
// repeated points dropped.
struct Side {
    std::vector<double> u, s;
    std::vector<Vec2> p;
    Side(const LayerSection& section, double u0) {
        const std::size_t n = section.u.size();
        for (std::size_t k = 0; k <= n; ++k) {
            const double uk = k < n ? section.u[k] : 2.0;
            if (uk < u0 - 1e-12 || uk > u0 + 1.0 + 1e-12) continue;
            const Vec2& q = section.points[k % n];
            const double d = p.empty() ? 0.0 : (q - p.back()).norm();
            if (!p.empty() && !(d > 0.0)) continue;
            s.push_back(p.empty() ? 0.0 : s.back() + d);
            u.push_back(uk);
            p.push_back(q);
        }
        for (std::size_t k = 0; k + 1 < p.size(); ++k) {
            const Vec2 d = p[k + 1] - p[k];
            double a = std::atan2(d.y(), d.x());
            if (!phi.empty()) a = phi.back() + std::remainder(a - phi.back(), 2.0 * pi);
            mid.push_back(0.5 * (s[k] + s[k + 1]));
            phi.push_back(a);
        }
    }
    // Arc length at parameter v, linear between the points, clamped to the side. `k` is where
    // the search starts (a point at or before v), left at v's segment: rising queries walk.
    double s_at(double v, std::size_t& k) const {
        if (v <= u.front()) return 0.0;
        if (v >= u.back()) return s.back();
        while (k + 2 < u.size() && u[k + 1] <= v) ++k;
        return s[k] + (v - u[k]) / (u[k + 1] - u[k]) * (s[k + 1] - s[k]);
    }
    // The unwrapped direction of the tangent (radians) at arc length t: linear between the
    // segments' midpoints, so each vertex's turn is spread over the halves of its two segments.
    // `k` as for s_at.
    double angle(double t, std::size_t& k) const {
        if (t <= mid.front()) return phi.front();
        if (t >= mid.back()) return phi.back();
        while (k + 2 < mid.size() && mid[k + 1] <= t) ++k;
        return phi[k] + (t - mid[k]) / (mid[k + 1] - mid[k]) * (phi[k + 1] - phi[k]);
    }

private:
    std::vector<double> mid, phi;
};

// For every fine cell of the side's parameter range (m cells of 1 / m), the parameter step per
// radian of turn: 1 / (curvature * ds/du), the curvature averaged over a few fine cells; the
// least over the sections.
std::vector<double> step_per_turn(const std::vector<const LayerSection*>& sections, double u0, std::size_t m) {
    std::vector<double> b(m, 1e300);
    const double du = 1.0 / static_cast<double>(m);
    for (const LayerSection* section : sections) {
        const Side side(*section, u0);
        std::size_t at_lo = 0, at_hi = 0, turn_lo = 0, turn_hi = 0;  // the queries rise with k
        for (std::size_t k = 0; k < m; ++k) {
            const double c = u0 + (static_cast<double>(k) + 0.5) * du;
            const double lo = side.s_at(c - 2.0 * du, at_lo), hi = side.s_at(c + 2.0 * du, at_hi);
            if (!(hi > lo)) continue;
            const double kappa = std::abs(side.angle(hi, turn_hi) - side.angle(lo, turn_lo)) / (hi - lo);
            const double dsdu = (hi - lo) / (std::min(c + 2.0 * du, u0 + 1.0) - std::max(c - 2.0 * du, u0));
            if (kappa > 0.0) b[k] = std::min(b[k], 1.0 / (kappa * dsdu));
        }
    }
    return b;
}

// Parameter step per fine cell: at most `turn` radians of turn per cell (`b` from
// step_per_turn) and at most `cap`, neighbouring steps differing by at most the factor `ratio`.
void target_spacing(const std::vector<double>& b, double turn, double cap, double ratio, std::vector<double>& h) {
    const std::size_t m = b.size();
    const double slope = (ratio - 1.0) / static_cast<double>(m);
    for (std::size_t k = 0; k < m; ++k) h[k] = std::min(cap, turn * b[k]);
    for (std::size_t k = 1; k < m; ++k) h[k] = std::min(h[k], h[k - 1] + slope);
    for (std::size_t k = m - 1; k-- > 0;) h[k] = std::min(h[k], h[k + 1] + slope);
}

double cells_of(const std::vector<double>& h) {
    double n = 0.0;
    for (double v : h) n += 1.0 / (static_cast<double>(h.size()) * v);
    return n;
}

// The spacing of one side's n cells: the widest cap (at most 1.5 / n) with which n cells fit
// at the turn limit; where none does, the smallest turn per cell with which they fit.
void fit_spacing(const std::vector<double>& b, int n, double turn, double ratio, std::vector<double>& h) {
    double lo = 1e-4 / n, hi = 1.5 / n, t = turn;
    target_spacing(b, t, hi, ratio, h);
    if (cells_of(h) < n) {
        for (int it = 0; it < 50; ++it) {
            const double mid = std::sqrt(lo * hi);
            target_spacing(b, t, mid, ratio, h);
            (cells_of(h) > n ? lo : hi) = mid;
        }
    } else {
        double tlo = turn, thi = 1e6;
        for (int it = 0; it < 60; ++it) {
            const double mid = std::sqrt(tlo * thi);
            target_spacing(b, mid, hi, ratio, h);
            (cells_of(h) > n ? tlo : thi) = mid;
        }
        t = thi;
    }
    target_spacing(b, t, hi, ratio, h);
}

// Parameters of one side's n + 1 wall nodes (u0 .. u0 + 1).
std::vector<double> side_parameters(const std::vector<const LayerSection*>& sections, double u0, int n,
                                    const OGridOptions& o) {
    const double turn = o.tuning.clustering > 0.0 ? o.tuning.wall_turn * pi / 180.0 / o.tuning.clustering : 1e300;
    const double ratio = o.tuning.wall_ratio;
    std::size_t m = std::max<std::size_t>(4000, 16 * static_cast<std::size_t>(n));
    std::vector<double> b, h;
    for (int pass = 0; pass < 2; ++pass) {
        b = step_per_turn(sections, u0, m);
        h.assign(m, 0.0);
        fit_spacing(b, n, turn, ratio, h);
        // Enough fine cells to resolve the smallest step (a tenth of it at least).
        const auto need = static_cast<std::size_t>(std::ceil(10.0 / *std::min_element(h.begin(), h.end())));
        if (need <= m || pass == 1) break;
        m = std::min<std::size_t>(need, 400000);
    }
    // Equidistribute 1 / h: node q where the cumulative count reaches q / n of the total.
    std::vector<double> cum(m + 1, 0.0);
    for (std::size_t k = 0; k < m; ++k) cum[k + 1] = cum[k] + 1.0 / h[k];
    std::vector<double> u(static_cast<std::size_t>(n) + 1, u0);
    u.back() = u0 + 1.0;
    std::size_t k = 0;
    for (int q = 1; q < n; ++q) {
        const double target = cum.back() * q / n;
        while (k + 1 < m && cum[k + 1] < target) ++k;
        u[static_cast<std::size_t>(q)] =
            u0 + (static_cast<double>(k) + (target - cum[k]) / (cum[k + 1] - cum[k])) / static_cast<double>(m);
    }
    return u;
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

// 1 for a row of height h at most 20 times thinner than the front's spacing ds, (20 h / ds)^2
// beyond: how much of the normals' smoothing and of the front's evening-out a row takes.
double thin_row_fade(double h, double ds) {
    if (!(ds > 20.0 * h)) return 1.0;
    const double f = 20.0 * h / ds;
    return f * f;
}

// Marches row j of `g` from row j - 1 by `height` metres. Each node moves along the normal of
// the chord between its neighbours, smoothed over its neighbours' (more passes the farther from
// the wall), and turned toward the bisector of its two edges' normals just as far as it takes to
// leave both edges at 30 degrees or more; the smoothing fades where the row is more than 20
// times thinner than the front's spacing (thin_row_fade). Away from the wall the new front is
// evened out (a tangential Laplacian), each node moved by at most 1.5 times the row's height,
// and faded alike.
void march_row(OGridBlock& g, int j, double height, const LayerSurface& layer, int smoothing) {
    const int n = g.ni;
    auto at = [&](int i) -> const Vec2& { return g.at((i + n) % n, j - 1); };
    std::vector<Vec2> normal(static_cast<std::size_t>(n)), tmp(normal.size());
    for (int i = 0; i < n; ++i) {
        const Vec2 d = at(i + 1) - at(i - 1);
        normal[static_cast<std::size_t>(i)] = Vec2(d.y(), -d.x()).normalized();
    }
    // Where the front is more than 20 row heights wide, a turned normal shears the thin quads:
    // each node takes thin_row_fade of its neighbours' share.
    std::vector<double> share(normal.size());
    for (int i = 0; i < n; ++i) {
        const double h = height / layer.scale(at(i).x()), ds = 0.5 * (at(i + 1) - at(i - 1)).norm();
        share[static_cast<std::size_t>(i)] = 0.25 * thin_row_fade(h, ds);
    }
    const int passes = std::min(smoothing, 2 * j);
    for (int pass = 0; pass < passes; ++pass) {
        for (int i = 0; i < n; ++i)
            tmp[static_cast<std::size_t>(i)] =
                (normal[static_cast<std::size_t>(i)] +
                 share[static_cast<std::size_t>(i)] * (normal[static_cast<std::size_t>((i + n - 1) % n)] +
                                                       normal[static_cast<std::size_t>((i + 1) % n)]))
                    .normalized();
        normal.swap(tmp);
    }
    constexpr double margin = 0.5;  // cos 60: within 60 degrees of both edges' normals
    for (int i = 0; i < n; ++i) {
        const Vec2 t1 = (at(i) - at(i - 1)).normalized(), t2 = (at(i + 1) - at(i)).normalized();
        const Vec2 n1(t1.y(), -t1.x()), n2(t2.y(), -t2.x());
        auto clear = [&](const Vec2& v) { return std::min(v.dot(n1), v.dot(n2)); };
        Vec2& v = normal[static_cast<std::size_t>(i)];
        if (clear(v) >= margin) continue;
        const Vec2 b = (n1 + n2).normalized();
        if (clear(b) < margin) {
            v = b;
            continue;
        }
        double lo = 0.0, hi = 1.0;
        for (int it = 0; it < 40; ++it) {
            const double w = 0.5 * (lo + hi);
            (clear(((1.0 - w) * v + w * b).normalized()) >= margin ? hi : lo) = w;
        }
        v = ((1.0 - hi) * v + hi * b).normalized();
    }
    for (int i = 0; i < n; ++i)
        g.at(i, j) = at(i) + normal[static_cast<std::size_t>(i)] * (height / layer.scale(at(i).x()));
    if (j < 2) return;
    for (int i = 0; i < n; ++i) {
        const Vec2 &a = g.at((i + n - 1) % n, j), &b = g.at((i + 1) % n, j), &p = g.at(i, j);
        const Vec2 t = (b - a).normalized();
        const double h = height / layer.scale(p.x()), ds = 0.5 * (b - a).norm();
        const double fade = thin_row_fade(h, ds);
        tmp[static_cast<std::size_t>(i)] = p + t * std::clamp(0.25 * fade * t.dot(a + b - 2.0 * p), -1.5 * h, 1.5 * h);
    }
    for (int i = 0; i < n; ++i) g.at(i, j) = tmp[static_cast<std::size_t>(i)];
}

}  // namespace

double OGridHeights::thickness() const {
    double t = 0.0;
    for (double v : h) t += v;
    return t;
}

double yplus_first_cell(double yplus, double reynolds, double* cf) {
    const double c = std::pow(2.0 * std::log10(reynolds) - 0.65, -2.3);
    if (cf) *cf = c;
    return yplus / (reynolds * std::sqrt(0.5 * c));
}

double median_wall_spacing(const LayerSection& section, const std::vector<Vec2>& wall) {
    std::vector<double> spacing;
    for (std::size_t i = 0; i < wall.size(); ++i) {
        const Vec2 &a = wall[i], &c = wall[(i + 1) % wall.size()];
        spacing.push_back((c - a).norm() * section.surface.scale(0.5 * (a.x() + c.x())));
    }
    std::nth_element(spacing.begin(), spacing.begin() + static_cast<std::ptrdiff_t>(spacing.size() / 2), spacing.end());
    return spacing[spacing.size() / 2];
}

OGridHeights plan_ogrid_heights(double h1, const OGridOptions& o, double max_thickness, double wall_spacing,
                                const std::string& where) {
    validate(o);
    const double max_outer = o.tuning.outer_size * wall_spacing;
    int rows = o.nj - 1;
    if (o.nj == 0)
        for (rows = 9; rows < 199 && h1 * std::pow(o.growth, rows - 1) < 0.5 * max_outer;) ++rows;
    auto make = [&](int from, double g_o) {
        OGridHeights r;
        r.outer_from = from;
        r.outer_growth = g_o;
        double h = h1;
        for (int j = 0; j < rows; ++j) {
            r.h.push_back(h);
            h *= j + 1 >= from ? g_o : o.growth;
        }
        return r;
    };
    auto fits = [&](const OGridHeights& r, bool outer) {
        return r.thickness() <= max_thickness && (!outer || r.h.back() <= max_outer);
    };
    OGridHeights r = make(rows, o.growth);
    if (fits(r, true)) return r;
    for (bool outer : {true, false})
        for (int from : {std::max(1, rows / 3), 1}) {
            if (!fits(make(from, 1.0), outer)) continue;
            double lo = 1.0, hi = o.growth;
            for (int it = 0; it < 60; ++it) {
                const double mid = 0.5 * (lo + hi);
                (fits(make(from, mid), outer) ? lo : hi) = mid;
            }
            r = make(from, lo);
            r.capped = true;
            return r;
        }
    std::ostringstream os;
    os << where << ": the O-grid does not fit in the blade passage: " << rows << " rows of the first cell " << h1
       << " m are " << rows * h1 << " m thick, more than " << max_thickness
       << " m (tuning.width_factor of the narrowest passage): reduce --first-cell or nj";
    throw MeshingError(os.str());
}

std::vector<double> ogrid_wall_parameters(const std::vector<const LayerSection*>& sections, const OGridOptions& o) {
    validate(o);
    if (sections.empty()) throw InvalidInputError("ogrid_wall_parameters: no sections");
    const int half = o.ni / 2;
    std::vector<double> u = side_parameters(sections, 0.0, half, o);
    const std::vector<double> u1 = side_parameters(sections, 1.0, o.ni - half, o);
    u.pop_back();
    u.insert(u.end(), u1.begin(), u1.end() - 1);
    return u;
}

std::vector<Vec2> ogrid_wall(const LayerSection& section, const std::vector<double>& u) {
    std::vector<Vec2> wall;
    wall.reserve(u.size());
    for (double v : u) wall.push_back(section.at(v));
    wall.front() = section.leading_edge();
    wall[u.size() / 2] = section.trailing_edge();
    return wall;
}

std::vector<Vec2> ogrid_wall_monitor(const LayerSection& section, const OGridOptions& o) {
    validate(o);
    const int half = o.ni / 2;
    std::vector<Vec2> side0, side1;
    const std::size_t te = std::lower_bound(section.u.begin(), section.u.end(), 1.0) - section.u.begin();
    for (std::size_t i = 0; i <= te; ++i) side0.push_back(section.points[i]);
    for (std::size_t i = te; i < section.points.size(); ++i) side1.push_back(section.points[i]);
    side1.push_back(section.points.front());
    std::vector<Vec2> wall = resample_by_monitor(side0, half, o.tuning.clustering);
    const std::vector<Vec2> w1 = resample_by_monitor(side1, o.ni - half, o.tuning.clustering);
    wall.pop_back();
    wall.insert(wall.end(), w1.begin(), w1.end() - 1);
    return wall;
}

bool ogrid_meets_limits(const OGridQuality& q) {
    return q.invalid_quads == 0 && q.min_jacobian_ratio >= 0.2 && q.min_angle >= 20.0 && q.max_angle <= 160.0;
}

double wall_turn(const std::vector<Vec2>& wall) {
    const std::size_t n = wall.size();
    double turn = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const Vec2 a = wall[i] - wall[(i + n - 1) % n], b = wall[(i + 1) % n] - wall[i];
        turn = std::max(turn, std::abs(std::atan2(cross(a, b), a.dot(b))));
    }
    return turn * 180.0 / pi;
}

double passage_width(const LayerSection& section, const std::vector<Vec2>& wall, double period) {
    const LayerSurface& layer = section.surface;
    const std::size_t n = wall.size();
    double width = 1e300;
    for (const Vec2& p : wall)
        for (double shift : {period, -period})
            for (std::size_t i = 0; i < n; ++i) {
                const Vec2 a = wall[i] + Vec2(0.0, shift), b = wall[(i + 1) % n] + Vec2(0.0, shift);
                const Vec2 d = b - a;
                const double f = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
                const Vec2 q = a + f * d;
                width = std::min(width, (p - q).norm() * 0.5 * (layer.scale(p.x()) + layer.scale(q.x())));
            }
    return width;
}

OGridBlock build_ogrid(const LayerSection& section, const std::vector<Vec2>& wall, const OGridHeights& heights,
                       const OGridOptions& o, int layer_index) {
    validate(o);
    if (static_cast<int>(wall.size()) != o.ni || static_cast<int>(heights.h.size()) != o.nj - 1)
        throw InvalidInputError("build_ogrid: the wall nodes and heights do not match the O-grid's ni x nj");
    const int n = o.ni;
    OGridBlock g{o.ni, o.nj, std::vector<Vec2>(static_cast<std::size_t>(o.ni * o.nj))};
    for (int i = 0; i < n; ++i) g.at(i, 0) = wall[static_cast<std::size_t>(i)];
    for (int j = 1; j < o.nj; ++j) {
        march_row(g, j, heights.h[static_cast<std::size_t>(j - 1)], section.surface, o.tuning.smoothing);
        for (int i = 0; i < n; ++i) {
            Vec2 p[4];
            quad_corners(g, i, j - 1, p);
            for (int c = 0; c < 4; ++c) {
                if (corner_cross(p, c) > 0.0) continue;
                std::ostringstream os;
                os << "layer " << layer_index << " (span " << section.surface.span()
                   << "): the O-grid folds at quad i = " << i << ", j = " << j - 1 << " (first cell "
                   << heights.h.front() << " m, growth " << o.growth << "): reduce --first-cell, --growth or nj";
                throw MeshingError(os.str());
            }
        }
    }
    return g;
}

OGridBlock build_ogrid(const LayerSection& section, double chord, const OGridOptions& o, int layer_index) {
    validate(o);
    const double h1 = o.yplus > 0.0           ? yplus_first_cell(o.yplus, o.reynolds) * chord
                      : o.first_cell_absolute ? o.first_cell
                                              : o.first_cell * chord;
    auto build = [&](const std::vector<Vec2>& wall) {
        const OGridHeights heights = plan_ogrid_heights(h1, o, 1e300, median_wall_spacing(section, wall),
                                                        "layer " + std::to_string(layer_index));
        OGridOptions rows = o;
        rows.nj = static_cast<int>(heights.h.size()) + 1;
        return build_ogrid(section, wall, heights, rows, layer_index);
    };
    if (o.tuning.wall != WallSpacing::resolved) {
        try {
            OGridBlock g = build(ogrid_wall_monitor(section, o));
            if (o.tuning.wall == WallSpacing::monitor || ogrid_meets_limits(ogrid_quality(g))) return g;
        } catch (const MeshingError&) {
            if (o.tuning.wall == WallSpacing::monitor) throw;
        }
    }
    return build(ogrid_wall(section, ogrid_wall_parameters({&section}, o)));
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
