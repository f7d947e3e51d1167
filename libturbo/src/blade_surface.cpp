#include "turbo/blade_surface.h"

#include "turbo/error.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

namespace turbo {

namespace {

constexpr double pi = 3.14159265358979323846;

double wrap_pi(double a) { return a - 2.0 * pi * std::round(a / (2.0 * pi)); }

std::string percent(double s) {
    std::ostringstream os;
    os.precision(4);
    os << 100.0 * s << " %";
    return os.str();
}

// "file:line: section k" for messages.
std::string where(const Blade& blade, std::size_t k) {
    const BladeSection& s = blade.sections[k];
    std::string w = s.file.empty() ? (blade.source.empty() ? "<blade>" : blade.source) : s.file;
    if (s.line > 0) w += ":" + std::to_string(s.line);
    w += ": section " + std::to_string(k + 1);
    if (!s.label.empty()) w += " (" + s.label + ")";
    return w;
}

// Weights of the natural cubic spline through knots x: value(at) = sum_k w[k] y[k], and the
// derivative weights dw. `second[i][k]` maps knot values to the second derivative at knot i.
// Beyond the end knots the spline continues as its tangent line (C2, as the natural end
// condition has zero curvature there).
void spline_weights(const std::vector<double>& x, const std::vector<std::vector<double>>& second, double at,
                    std::vector<double>& w, std::vector<double>& dw) {
    const std::size_t K = x.size();
    w.assign(K, 0.0);
    dw.assign(K, 0.0);
    if (K == 1) {
        w[0] = 1.0;
        return;
    }
    auto eval_interval = [&](std::size_t i, double v, double* wv, double* dv) {
        const double h = x[i + 1] - x[i];
        const double a = (x[i + 1] - v) / h, b = (v - x[i]) / h;
        wv[i] += a;
        wv[i + 1] += b;
        dv[i] -= 1.0 / h;
        dv[i + 1] += 1.0 / h;
        const double ca = (a * a * a - a) * h * h / 6.0, cb = (b * b * b - b) * h * h / 6.0;
        const double da = -(3.0 * a * a - 1.0) * h / 6.0, db = (3.0 * b * b - 1.0) * h / 6.0;
        for (std::size_t k = 0; k < K; ++k) {
            wv[k] += ca * second[i][k] + cb * second[i + 1][k];
            dv[k] += da * second[i][k] + db * second[i + 1][k];
        }
    };
    if (at < x.front() || at > x.back()) {
        const bool left = at < x.front();
        const std::size_t i = left ? 0 : K - 2;
        const double x0 = left ? x.front() : x.back();
        std::vector<double> w0(K, 0.0), d0(K, 0.0);
        eval_interval(i, x0, w0.data(), d0.data());
        for (std::size_t k = 0; k < K; ++k) {
            w[k] = w0[k] + (at - x0) * d0[k];
            dw[k] = d0[k];
        }
        return;
    }
    std::size_t i = std::upper_bound(x.begin(), x.end(), at) - x.begin();
    i = std::min(i == 0 ? 0 : i - 1, K - 2);
    eval_interval(i, at, w.data(), dw.data());
}

std::vector<std::vector<double>> natural_spline_operator(const std::vector<double>& x) {
    const std::size_t K = x.size();
    std::vector<std::vector<double>> G(K, std::vector<double>(K, 0.0));
    if (K < 3) return G;
    const std::size_t n = K - 2;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n), B = Eigen::MatrixXd::Zero(n, K);
    for (std::size_t r = 0; r < n; ++r) {
        const std::size_t i = r + 1;
        const double h0 = x[i] - x[i - 1], h1 = x[i + 1] - x[i];
        A(r, r) = 2.0 * (h0 + h1);
        if (r > 0) A(r, r - 1) = h0;
        if (r + 1 < n) A(r, r + 1) = h1;
        B(r, i - 1) = 6.0 / h0;
        B(r, i) = -6.0 / h0 - 6.0 / h1;
        B(r, i + 1) = 6.0 / h1;
    }
    const Eigen::MatrixXd M = A.partialPivLu().solve(B);
    for (std::size_t r = 0; r < n; ++r)
        for (std::size_t k = 0; k < K; ++k) G[r + 1][k] = M(r, k);
    return G;
}

// Linear interpolation of a closed loop's values at parameter u, the loop's points at
// ascending parameters us (us[0] = 0) and the loop closing at u = 2.
double loop_at(const std::vector<double>& us, const std::vector<double>& v, double u) {
    const std::size_t n = us.size();
    const std::size_t i = std::upper_bound(us.begin(), us.end(), u) - us.begin() - 1;
    const double u1 = i + 1 < n ? us[i + 1] : 2.0;
    const double v1 = i + 1 < n ? v[i + 1] : v[0];
    const double f = (u - us[i]) / (u1 - us[i]);
    if (f == 0.0) return v[i];
    return v[i] + f * (v1 - v[i]);
}

// A section's points in the meridional map's (t, s) and in theta, in file order.
struct SectionCoordinates {
    std::vector<double> t, s, theta;
};

// Section \p k's points, checked (finite, off the axis) and mapped; on an annular machine theta
// is kept on the sheet of the section before (\p previous_theta, updated to this one's mean).
SectionCoordinates section_coordinates(const Blade& blade, std::size_t k, const MeridionalMap& map,
                                       double& previous_theta) {
    const bool annular = blade.kind == MachineKind::annular;
    const std::vector<Vec3>& pts = blade.sections[k].points;
    const std::size_t n = pts.size();
    if (n < 8)
        throw InvalidInputError(where(blade, k) + " has " + std::to_string(n) + " points; at least 8 are needed");
    SectionCoordinates c{std::vector<double>(n), std::vector<double>(n), std::vector<double>(n)};
    std::vector<double>&t = c.t, &s = c.s, &theta = c.theta;
    for (std::size_t j = 0; j < n; ++j) {
        const Vec3& p = pts[j];
        if (!p.allFinite())
            throw InvalidInputError(where(blade, k) + ": point " + std::to_string(j + 1) + " is not finite");
        Vec2 mer;
        if (annular) {
            const double r = std::hypot(p.x(), p.y());
            if (!(r > 0.0))
                throw InvalidInputError(where(blade, k) + ": point " + std::to_string(j + 1) + " lies on the axis");
            mer = {p.z(), r};
            theta[j] = std::atan2(p.y(), p.x());
            if (j > 0) theta[j] = theta[j - 1] + wrap_pi(theta[j] - theta[j - 1]);
        } else {
            mer = {p.x(), p.z()};
            theta[j] = p.y();
        }
        const Vec2 q = map.to_ts(mer);
        t[j] = q.x();
        s[j] = q.y();
    }
    if (annular) {
        // Keep neighbouring sections on the same sheet of theta.
        const double mean = std::accumulate(theta.begin(), theta.end(), 0.0) / n;
        const double ref = k == 0 ? 0.0 : previous_theta;
        const double shift = 2.0 * pi * std::round((ref - mean) / (2.0 * pi));
        for (double& v : theta) v += shift;
        previous_theta = mean + shift;
    }
    return c;
}

// Section \p k's polygon \p q (in m', theta) must be a closed loop without repeated points
// that neither intersects itself nor overlaps its neighbour one pitch (\p period) away.
void check_section_loop(const Blade& blade, std::size_t k, const std::vector<Vec2>& q, double period) {
    const std::size_t n = q.size();
    double longest = 0.0;
    for (std::size_t j = 0; j + 1 < n; ++j) {
        const double len = (q[j + 1] - q[j]).norm();
        if (len == 0.0)
            throw InvalidInputError(where(blade, k) + ": point " + std::to_string(j + 2) +
                                    " repeats the point before it");
        longest = std::max(longest, len);
    }
    const double gap = (q.front() - q.back()).norm();
    if (gap > 2.0 * longest) {
        std::ostringstream os;
        os << where(blade, k) << " is open: its last point is " << gap / longest
           << " times the longest segment away from its first";
        throw InvalidInputError(os.str());
    }
    if (const auto hit = find_self_intersection(q))
        throw InvalidInputError(where(blade, k) + " intersects itself: the segment from point " +
                                std::to_string(hit->first + 1) + " crosses the one from point " +
                                std::to_string(hit->second + 1));
    std::vector<Vec2> next = q;
    for (Vec2& v : next) v.y() += period;
    if (polygons_overlap(q, next))
        throw InvalidInputError(where(blade, k) +
                                " overlaps its neighbour one pitch "
                                "away: the blade count or pitch is wrong");
}

// A section's loop order and parameters.
struct SectionLoop {
    std::vector<std::size_t> order;  // loop position -> file index
    std::vector<double> u;           // per loop position: 0 at the LE, 1 at the TE, up to 2
};

// Loop order: counter-clockwise, starting at the leading edge (the end of the farthest pair
// lower in m'); the parameter runs by arc length from 0 there to 1 at the trailing edge and on
// towards 2.
SectionLoop loop_order(const std::vector<Vec2>& q) {
    const std::size_t n = q.size();
    SectionLoop lp;
    std::vector<std::size_t>& order = lp.order;
    order.resize(n);
    std::iota(order.begin(), order.end(), 0);
    if (signed_area(q) < 0.0) std::reverse(order.begin(), order.end());
    std::vector<Vec2> qo(n);
    for (std::size_t j = 0; j < n; ++j) qo[j] = q[order[j]];
    auto [a, b] = farthest_pair(qo);
    if (qo[b].x() < qo[a].x()) std::swap(a, b);
    std::rotate(order.begin(), order.begin() + a, order.end());
    const std::size_t te = (b + n - a) % n;
    std::vector<double> len(n + 1, 0.0);
    for (std::size_t j = 0; j < n; ++j) len[j + 1] = len[j] + (q[order[(j + 1) % n]] - q[order[j]]).norm();
    lp.u.resize(n);
    for (std::size_t j = 0; j < n; ++j) {
        lp.u[j] = j <= te ? len[j] / len[te] : 1.0 + (len[j] - len[te]) / (len[n] - len[te]);
    }
    lp.u[te] = 1.0;
    return lp;
}

// Section \p k (k > 0) must lie above the one before it at its mean span. Span ranges may
// overlap (sections cut on planes or cones); that no point lies below its counterpart on the
// section before is checked once the sections share their parameters.
void check_above(const Blade& blade, std::size_t k, const std::vector<double>& spans) {
    const double sigma = spans[k];
    if (!(sigma > spans[k - 1]))
        throw InvalidInputError(where(blade, k) + " lies at " + percent(sigma) +
                                " span, not above the section before it at " + percent(spans[k - 1]) +
                                ": sections must run from hub to shroud");
}

// At least two sections, reaching within \p reach of span of the hub and of the shroud.
void check_reach(const Blade& blade, const std::vector<double>& spans, double reach) {
    const std::size_t K = spans.size();
    if (K == 1)
        throw InvalidInputError(where(blade, 0) +
                                " is the only section: at least two are needed to define the "
                                "blade from hub to shroud");
    if (spans.front() > reach)
        throw InvalidInputError(where(blade, 0) + " lies at " + percent(spans.front()) +
                                " span: the blade can be extended by at most " + percent(reach) +
                                " of span to reach the hub");
    if (spans.back() < 1.0 - reach)
        throw InvalidInputError(where(blade, K - 1) + " lies at " + percent(spans.back()) +
                                " span: the blade can be extended by at most " + percent(reach) +
                                " of span to reach the shroud");
}

}  // namespace

Vec2 LayerSection::at(double uu) const {
    uu = std::fmod(uu, 2.0);
    if (uu < 0.0) uu += 2.0;
    const std::size_t n = u.size();
    const std::size_t i = std::upper_bound(u.begin(), u.end(), uu) - u.begin() - 1;
    const double u1 = i + 1 < n ? u[i + 1] : 2.0;
    const Vec2& p1 = i + 1 < n ? points[i + 1] : points[0];
    const double f = (uu - u[i]) / (u1 - u[i]);
    if (f == 0.0) return points[i];
    return points[i] + f * (p1 - points[i]);
}

Vec2 LayerSection::trailing_edge() const {
    const std::size_t i = std::lower_bound(u.begin(), u.end(), 1.0) - u.begin();
    return points[i];
}

BladeSurface::BladeSurface(const Blade& blade, const BladeSurfaceOptions& options) : blade_(blade), map_(blade) {
    validate(options);
    const std::size_t K = blade.sections.size();
    if (K == 0) throw InvalidInputError(blade.source + ": no blade sections");
    const bool annular = blade.kind == MachineKind::annular;
    if (annular && blade.blade_count < 1)
        throw InvalidInputError(blade.source + ": the blade count must be at least 1");
    if (!annular && !(blade.pitch > 0.0))
        throw InvalidInputError(blade.source + ": the cascade pitch must be positive");

    std::vector<std::vector<double>> us(K), ts(K), ss(K), th(K);  // in loop order from the LE
    input_u_.resize(K);
    double previous_theta = 0.0;
    for (std::size_t k = 0; k < K; ++k) {
        const SectionCoordinates c = section_coordinates(blade, k, map_, previous_theta);
        const std::vector<double>&t = c.t, &s = c.s, &theta = c.theta;
        const std::size_t n = t.size();
        const double sigma = std::accumulate(s.begin(), s.end(), 0.0) / n;
        const LayerSurface layer(map_, sigma);
        std::vector<Vec2> q(n);
        for (std::size_t j = 0; j < n; ++j) q[j] = {layer.m_of_t(t[j]), theta[j]};
        check_section_loop(blade, k, q, map_.period());
        SectionLoop lp = loop_order(q);
        const std::vector<std::size_t>& order = lp.order;
        us[k] = std::move(lp.u);
        input_u_[k].resize(n);
        ts[k].resize(n);
        ss[k].resize(n);
        th[k].resize(n);
        for (std::size_t j = 0; j < n; ++j) {
            input_u_[k][order[j]] = us[k][j];
            ts[k][j] = t[order[j]];
            ss[k][j] = s[order[j]];
            th[k][j] = theta[order[j]];
            if (std::abs(s[j] - sigma) > 1e-12) flat_ = false;
        }
        spans_.push_back(sigma);
        if (k > 0) check_above(blade, k, spans_);
    }
    check_reach(blade, spans_, options.max_extrapolation);

    // Common parameters: every section's own, so each is reproduced at its vertices.
    std::vector<double> all;
    for (const auto& v : us) all.insert(all.end(), v.begin(), v.end());
    std::sort(all.begin(), all.end());
    for (double v : all)
        if (u_.empty() || v - u_.back() > 1e-12) u_.push_back(v);
    t_.assign(K, std::vector<double>(u_.size()));
    s_ = theta_ = t_;
    for (std::size_t k = 0; k < K; ++k)
        for (std::size_t i = 0; i < u_.size(); ++i) {
            t_[k][i] = loop_at(us[k], ts[k], u_[i]);
            s_[k][i] = loop_at(us[k], ss[k], u_[i]);
            theta_[k][i] = loop_at(us[k], th[k], u_[i]);
        }
    for (std::size_t k = 1; k < K; ++k)
        for (std::size_t i = 0; i < u_.size(); ++i)
            if (!(s_[k][i] > s_[k - 1][i])) {
                std::ostringstream os;
                os << where(blade, k) << " crosses section " << k;
                if (!blade.sections[k - 1].label.empty()) os << " (" << blade.sections[k - 1].label << ")";
                os << " at " << (u_[i] <= 1.0 ? "the first side, " : "the second side, ")
                   << std::lround(100.0 * (u_[i] <= 1.0 ? u_[i] : 2.0 - u_[i]))
                   << " % of the way from the leading edge: it reaches down to " << percent(s_[k][i])
                   << " span there, the other up to " << percent(s_[k - 1][i]);
                throw InvalidInputError(os.str());
            }
    second_ = natural_spline_operator(spans_);
}

double BladeSurface::solve_sigma(std::size_t i, double span) const {
    const std::size_t K = spans_.size();
    std::vector<double> w, dw;
    auto g = [&](double sigma, double* dg) {
        spline_weights(spans_, second_, sigma, w, dw);
        double v = -span, d = 0.0;
        for (std::size_t k = 0; k < K; ++k) {
            v += w[k] * s_[k][i];
            d += dw[k] * s_[k][i];
        }
        if (dg) *dg = d;
        return v;
    };
    // Bracket the crossing, then safeguarded Newton.
    double lo = spans_.front() - 1.0, hi = spans_.back() + 1.0;
    double glo = g(lo, nullptr), ghi = g(hi, nullptr);
    for (int it = 0; it < 8 && glo * ghi > 0.0; ++it) {
        lo -= 2.0 * (hi - lo);
        hi += 2.0 * (hi - lo);
        glo = g(lo, nullptr);
        ghi = g(hi, nullptr);
    }
    if (glo * ghi > 0.0 || glo > ghi) {
        std::ostringstream os;
        os << "the blade surface does not cross the layer at span " << span << " at u = " << u_[i];
        throw MeshingError(os.str());
    }
    double x = std::clamp(span, lo, hi);
    for (int it = 0; it < 100; ++it) {
        double d = 0.0;
        const double v = g(x, &d);
        if (v == 0.0) return x;
        (v < 0.0 ? lo : hi) = x;
        double next = d > 0.0 ? x - v / d : 0.5 * (lo + hi);
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        if (std::abs(next - x) <= 1e-15 * std::max(1.0, std::abs(x))) return next;
        x = next;
    }
    return x;
}

LayerSection BladeSurface::section(double span) const {
    LayerSection out{LayerSurface(map_, span), u_, {}};
    out.points.resize(u_.size());
    const std::size_t K = spans_.size();
    std::vector<double> w, dw;
    if (flat_) spline_weights(spans_, second_, span, w, dw);
    for (std::size_t i = 0; i < u_.size(); ++i) {
        if (!flat_) spline_weights(spans_, second_, solve_sigma(i, span), w, dw);
        double t = 0.0, theta = 0.0;
        for (std::size_t k = 0; k < K; ++k) {
            t += w[k] * t_[k][i];
            theta += w[k] * theta_[k][i];
        }
        out.points[i] = {out.surface.m_of_t(t), theta};
    }
    return out;
}

}  // namespace turbo
