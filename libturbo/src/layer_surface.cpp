#include "turbo/layer_surface.h"

#include "turbo/error.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace turbo {

namespace {

constexpr double pi = 3.14159265358979323846;

std::string where(const Blade& blade, int line) {
    std::ostringstream os;
    os << (blade.source.empty() ? "<blade>" : blade.source);
    if (line > 0) os << ':' << line;
    return os.str();
}

// log1p(x)/x and expm1(y)/y, continuous through 0: the m'(l) map of a segment whose radius
// changes linearly, written so that a cylinder (k = 0) needs no special case.
double log1p_over(double x) { return std::abs(x) < 1e-8 ? 1.0 - x / 2.0 + x * x / 3.0 : std::log1p(x) / x; }
double expm1_over(double y) { return std::abs(y) < 1e-8 ? 1.0 + y / 2.0 + y * y / 6.0 : std::expm1(y) / y; }

// Normalised arc-length parameters of a polyline.
std::vector<double> arc_parameters(const std::vector<Vec2>& c) {
    std::vector<double> t(c.size(), 0.0);
    for (std::size_t i = 1; i < c.size(); ++i) t[i] = t[i - 1] + (c[i] - c[i - 1]).norm();
    const double total = t.back();
    for (double& v : t) v /= total;
    t.back() = 1.0;
    return t;
}

Vec2 polyline_at(const std::vector<Vec2>& c, const std::vector<double>& t, double x) {
    const std::size_t i =
        std::min<std::size_t>(std::upper_bound(t.begin() + 1, t.end() - 1, x) - t.begin() - 1, t.size() - 2);
    const double f = (x - t[i]) / (t[i + 1] - t[i]);
    if (f == 0.0) return c[i];
    if (f == 1.0) return c[i + 1];
    return c[i] + f * (c[i + 1] - c[i]);
}

std::vector<Vec2> checked_curve(const Blade& blade, std::vector<Vec2> c, const char* name, int line) {
    if (c.size() < 2) throw InvalidInputError(where(blade, line) + ": the " + name + " curve needs at least 2 points");
    for (std::size_t i = 0; i < c.size(); ++i) {
        if (!std::isfinite(c[i].x()) || !std::isfinite(c[i].y()))
            throw InvalidInputError(where(blade, line) + ": " + name + " point " + std::to_string(i + 1) +
                                    " is not a finite number");
        if (c[i].y() <= 0.0)
            throw InvalidInputError(where(blade, line) + ": " + name + " point " + std::to_string(i + 1) +
                                    " has radius <= 0");
        if (i > 0 && c[i] == c[i - 1])
            throw InvalidInputError(where(blade, line) + ": " + name + " point " + std::to_string(i + 1) +
                                    " repeats the point before it");
    }
    // Both curves run from inlet to outlet: downstream is +z (or +r for a radial end).
    const Vec2 d = c.back() - c.front();
    if (d.x() < 0.0 || (d.x() == 0.0 && d.y() < 0.0)) std::reverse(c.begin(), c.end());
    return c;
}

}  // namespace

MeridionalMap::MeridionalMap(const Blade& blade) : kind_(blade.kind), period_(blade.period()) {
    if (kind_ == MachineKind::cascade) {
        if (!std::isfinite(blade.span_hub) || !std::isfinite(blade.span_shroud) ||
            !(blade.span_shroud > blade.span_hub))
            throw InvalidInputError(where(blade, blade.hub_line) +
                                    ": the cascade's shroud plane must lie above its hub plane");
        z_hub_ = blade.span_hub;
        z_shroud_ = blade.span_shroud;
        t_ = {0.0, 1.0};
        return;
    }
    const std::vector<Vec2> hub = checked_curve(blade, blade.hub, "hub", blade.hub_line);
    const std::vector<Vec2> shroud = checked_curve(blade, blade.shroud, "shroud", blade.shroud_line);
    const std::vector<double> th = arc_parameters(hub), ts = arc_parameters(shroud);
    std::vector<double> t;
    std::merge(th.begin(), th.end(), ts.begin(), ts.end(), std::back_inserter(t));
    for (double v : t)
        if (t_.empty() || v - t_.back() > 1e-12) t_.push_back(v);
    t_.back() = 1.0;
    for (double v : t_) {
        hub_.push_back(polyline_at(hub, th, v));
        shroud_.push_back(polyline_at(shroud, ts, v));
    }
    // Every cell between matched points must be a positively oriented quadrilateral: hub
    // below shroud, the two curves apart everywhere.
    int negative = 0;
    std::size_t bad = 0;
    for (std::size_t i = 0; i + 1 < t_.size(); ++i) {
        const Vec2 dh = hub_[i + 1] - hub_[i], ds = shroud_[i + 1] - shroud_[i];
        const double c[4] = {cross(dh, shroud_[i] - hub_[i]), cross(dh, shroud_[i + 1] - hub_[i + 1]),
                             cross(ds, shroud_[i] - hub_[i]), cross(ds, shroud_[i + 1] - hub_[i + 1])};
        const bool pos = c[0] > 0 && c[1] > 0 && c[2] > 0 && c[3] > 0;
        const bool neg = c[0] < 0 && c[1] < 0 && c[2] < 0 && c[3] < 0;
        negative += neg;
        if (!pos && bad == 0) bad = i + 1;
    }
    if (negative == static_cast<int>(t_.size()) - 1)
        throw InvalidInputError(where(blade, blade.hub_line) + ": the hub curve lies above the shroud curve");
    if (bad != 0) {
        const Vec2 p = hub_[bad - 1];
        std::ostringstream os;
        os << where(blade, blade.hub_line) << ": the hub and shroud curves cross or touch near z = " << p.x()
           << ", r = " << p.y();
        throw InvalidInputError(os.str());
    }
}

Vec2 MeridionalMap::point(double t, double s) const {
    if (kind_ == MachineKind::cascade) return {t, z_hub_ + s * (z_shroud_ - z_hub_)};
    const std::size_t i =
        std::min<std::size_t>(std::upper_bound(t_.begin() + 1, t_.end() - 1, t) - t_.begin() - 1, t_.size() - 2);
    const double f = (t - t_[i]) / (t_[i + 1] - t_[i]);
    const Vec2 h = hub_[i] + f * (hub_[i + 1] - hub_[i]);
    const Vec2 g = shroud_[i] + f * (shroud_[i + 1] - shroud_[i]);
    return (1.0 - s) * h + s * g;
}

Vec2 MeridionalMap::to_ts(const Vec2& p) const {
    if (kind_ == MachineKind::cascade) return {p.x(), (p.y() - z_hub_) / (z_shroud_ - z_hub_)};
    // Each cell is a bilinear patch P(f, s) = A + f B + s C + f s D; invert it in closed form
    // (a quadratic in f), then polish with one Newton step.
    double best_out = 1e300;
    Vec2 best(0.0, 0.0);
    const std::size_t cells = t_.size() - 1;
    for (std::size_t i = 0; i < cells; ++i) {
        const Vec2 A = hub_[i], B = hub_[i + 1] - hub_[i], C = shroud_[i] - hub_[i];
        const Vec2 D = (shroud_[i + 1] - shroud_[i]) - B, Q = p - A;
        const double a = cross(B, D), b = cross(B, C) - cross(Q, D), c = -cross(Q, C);
        double roots[2];
        int nroots = 0;
        if (std::abs(a) <= 1e-14 * std::abs(b)) {
            if (b != 0.0) roots[nroots++] = -c / b;
        } else {
            const double disc = b * b - 4.0 * a * c;
            if (disc >= 0.0) {
                const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
                if (q != 0.0) roots[nroots++] = c / q;
                roots[nroots++] = q / a;
            }
        }
        for (int r = 0; r < nroots; ++r) {
            double f = roots[r];
            Vec2 E = C + f * D;
            double s = (Q - f * B).dot(E) / E.squaredNorm();
            for (int it = 0; it < 2; ++it) {
                const Vec2 F = f * B + s * C + f * s * D - Q;
                const Vec2 jf = B + s * D, js = C + f * D;
                const double det = cross(jf, js);
                if (det == 0.0) break;
                f -= cross(F, js) / det;
                s -= cross(jf, F) / det;
            }
            // A root where the patch degenerates (straight endwalls that meet when extended:
            // C + f D = 0 there, any s maps to the same point) gives no inverse: keep only a
            // finite (f, s) that maps back to p.
            const Vec2 back = f * B + s * C + f * s * D;
            if (!std::isfinite(f) || !std::isfinite(s) ||
                !((back - Q).norm() <= 1e-9 * (C.norm() + B.norm() + Q.norm())))
                continue;
            // Outside [0, 1] only the first and last cells extrapolate.
            double out = std::max({0.0, -f, f - 1.0});
            if ((f < 0.0 && i != 0) || (f > 1.0 && i + 1 != cells)) out += 1.0;
            if (out < best_out) {
                best_out = out;
                best = {t_[i] + f * (t_[i + 1] - t_[i]), s};
            }
        }
        if (best_out == 0.0) break;
    }
    return best;
}

LayerSurface::LayerSurface(const MeridionalMap& map, double span)
    : kind_(map.kind()), span_(span), period_(map.period()) {
    if (kind_ == MachineKind::cascade) {
        z_ = map.point(0.0, span).y();
        return;
    }
    const std::vector<double>& t = map.breakpoints();
    double m = 0.0;
    for (std::size_t i = 0; i + 1 < t.size(); ++i) {
        Segment g;
        g.t0 = t[i];
        g.t1 = t[i + 1];
        g.a = map.point(g.t0, span);
        g.b = map.point(g.t1, span);
        g.length = (g.b - g.a).norm();
        if (!(g.a.y() > 0.0) || !(g.b.y() > 0.0)) {
            std::ostringstream os;
            os << "the layer at span " << span << " reaches the axis (r <= 0)";
            throw InvalidInputError(os.str());
        }
        if (g.length == 0.0) continue;
        g.k = (g.b.y() - g.a.y()) / g.length;
        g.m0 = m;
        m += g.length / g.a.y() * log1p_over(g.k * g.length / g.a.y());
        g.m1 = m;
        segments_.push_back(g);
    }
    if (segments_.empty()) throw InvalidInputError("the layer at span has zero length");
}

const LayerSurface::Segment& LayerSurface::segment_of_t(double t) const {
    auto it =
        std::upper_bound(segments_.begin(), segments_.end(), t, [](double v, const Segment& g) { return v < g.t1; });
    return it == segments_.end() ? segments_.back() : *it;
}

const LayerSurface::Segment& LayerSurface::segment_of_m(double m) const {
    auto it =
        std::upper_bound(segments_.begin(), segments_.end(), m, [](double v, const Segment& g) { return v < g.m1; });
    return it == segments_.end() ? segments_.back() : *it;
}

namespace {
// Arc length l along segment (a, r0, k) where m' - m0 = dm, and back.
double length_of(double r0, double k, double dm) { return r0 * dm * expm1_over(k * dm); }
double m_of(double r0, double k, double l) {
    const double x = k * l / r0;
    if (x <= -1.0) throw InvalidInputError("a layer surface extrapolated past its ends reaches the axis");
    return l / r0 * log1p_over(x);
}
}  // namespace

Vec2 LayerSurface::meridional_point(double m) const {
    if (kind_ == MachineKind::cascade) return {m, z_};
    const Segment& g = segment_of_m(m);
    const double l = length_of(g.a.y(), g.k, m - g.m0);
    if (!(g.a.y() + g.k * l > 0.0))
        throw InvalidInputError("a layer surface extrapolated past its ends reaches the axis");
    return along(g, l);
}

Vec3 LayerSurface::to_3d(const Vec2& q) const {
    if (kind_ == MachineKind::cascade) return {q.x(), q.y(), z_};
    const Vec2 zr = meridional_point(q.x());
    return {zr.y() * std::cos(q.y()), zr.y() * std::sin(q.y()), zr.x()};
}

Vec2 LayerSurface::from_3d(const Vec3& p, double theta_ref) const {
    if (kind_ == MachineKind::cascade) return {p.x(), p.y()};
    const Vec2 zr(p.z(), std::hypot(p.x(), p.y()));
    // The nearest segment; the end segments extend beyond their ends.
    double best = 1e300, l_best = 0.0;
    const Segment* g_best = &segments_.front();
    for (std::size_t i = 0; i < segments_.size(); ++i) {
        const Segment& g = segments_[i];
        const Vec2 dir = (g.b - g.a) / g.length;
        double l = (zr - g.a).dot(dir);
        double lc = l;
        if (i != 0) lc = std::max(lc, 0.0);
        if (i + 1 != segments_.size()) lc = std::min(lc, g.length);
        const double d = (g.a + lc * dir - zr).norm();
        if (d < best) {
            best = d;
            l_best = lc;
            g_best = &g;
        }
    }
    const double m = g_best->m0 + m_of(g_best->a.y(), g_best->k, l_best);
    double theta = std::atan2(p.y(), p.x());
    theta += 2.0 * pi * std::round((theta_ref - theta) / (2.0 * pi));
    return {m, theta};
}

double LayerSurface::scale(double m) const { return kind_ == MachineKind::cascade ? 1.0 : meridional_point(m).y(); }

double LayerSurface::m_of_t(double t) const {
    if (kind_ == MachineKind::cascade) return t;
    const Segment& g = segment_of_t(t);
    return g.m0 + m_of(g.a.y(), g.k, (t - g.t0) / (g.t1 - g.t0) * g.length);
}

double LayerSurface::t_of_m(double m) const {
    if (kind_ == MachineKind::cascade) return m;
    const Segment& g = segment_of_m(m);
    return g.t0 + length_of(g.a.y(), g.k, m - g.m0) / g.length * (g.t1 - g.t0);
}

double LayerSurface::m_at_axial(double z) const {
    if (kind_ == MachineKind::cascade) return z;
    for (std::size_t i = 0; i < segments_.size(); ++i) {
        const Segment& g = segments_[i];
        const double dz = g.b.x() - g.a.x();
        if (dz == 0.0) continue;
        const double f = (z - g.a.x()) / dz;
        const bool first = i == 0, last = i + 1 == segments_.size();
        if ((f >= 0.0 || first) && (f <= 1.0 || last)) return g.m0 + m_of(g.a.y(), g.k, f * g.length);
    }
    std::ostringstream os;
    os << "the layer at span " << span_ << " does not reach the axial position z = " << z;
    throw InvalidInputError(os.str());
}

bool evenly_spaced(const std::vector<double>& spans) {
    for (std::size_t k = 0; k + 1 < spans.size(); ++k)
        if (spans[k + 1] - spans[k] < (1.0 - 1e-9) / static_cast<double>(spans.size() - 1)) return false;
    return true;
}

std::vector<double> layer_spans(int count, double cluster_first) {
    if (count < 2)
        throw InvalidInputError("the number of layers must be at least 2 (got " + std::to_string(count) + ")");
    std::vector<double> s(count);
    const int n = count - 1;
    if (cluster_first == 0.0) {
        for (int i = 0; i <= n; ++i) s[i] = static_cast<double>(i) / n;
        s.back() = 1.0;
        return s;
    }
    if (!(cluster_first > 0.0) || cluster_first > 1.0 / n + 1e-15) {
        std::ostringstream os;
        os << "the first layer spacing must lie in (0, " << 1.0 / n << "] for " << count << " layers (got "
           << cluster_first << ")";
        throw InvalidInputError(os.str());
    }
    // Symmetric geometric growth from both endwalls: h, hq, hq^2, ... toward mid-span, with an
    // odd interval count sharing one middle interval. Solve for q >= 1 by bisection.
    const int half = n / 2;
    auto total = [&](double q) {
        double sum = 0.0, h = cluster_first;
        for (int i = 0; i < half; ++i, h *= q) sum += 2.0 * h;
        if (n % 2 == 1) sum += h;
        return sum;
    };
    double lo = 1.0, hi = 2.0;
    while (total(hi) < 1.0) hi *= 2.0;
    for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
        const double mid = 0.5 * (lo + hi);
        (total(mid) < 1.0 ? lo : hi) = mid;
    }
    const double q = 0.5 * (lo + hi);
    std::vector<double> h(n);
    double g = cluster_first;
    for (int i = 0; i < half; ++i, g *= q) h[i] = h[n - 1 - i] = g;
    if (n % 2 == 1) h[half] = g;
    s[0] = 0.0;
    for (int i = 0; i < n; ++i) s[i + 1] = s[i] + h[i];
    for (int i = 0; i <= n; ++i) s[i] /= s[n];  // exact end point despite round-off
    s.back() = 1.0;
    return s;
}

}  // namespace turbo
