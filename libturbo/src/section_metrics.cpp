#include "turbo/section_metrics.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>

namespace turbo {

namespace {

constexpr double rad2deg = 180.0 / 3.14159265358979323846;

// Radius of the largest circle tangent at p (centre p + d n) that touches the polyline only
// from inside: the smallest d at which it meets a vertex or the interior of a segment, each in
// closed form. Infinite if nothing is in reach.
double inscribed_radius(const Vec2& p, const Vec2& n, const std::vector<Vec2>& line) {
    double best = std::numeric_limits<double>::infinity();
    for (const Vec2& q : line) {
        const double along = n.dot(q - p);
        if (along > 0.0) best = std::min(best, (q - p).squaredNorm() / (2.0 * along));
    }
    for (std::size_t i = 0; i + 1 < line.size(); ++i) {
        const Vec2 a = line[i], t = line[i + 1] - line[i];
        const double len = t.norm();
        if (len == 0.0) continue;
        Vec2 m(-t.y() / len, t.x() / len);
        double sp = m.dot(p - a);
        if (sp < 0.0) m = -m, sp = -sp;
        const double den = 1.0 - m.dot(n);
        if (den <= 1e-15) continue;
        const double d = sp / den;
        const Vec2 foot = p + d * n - d * m;
        const double f = (foot - a).dot(t) / (len * len);
        if (d > 0.0 && f >= 0.0 && f <= 1.0) best = std::min(best, d);
    }
    return best;
}

}  // namespace

CamberLine camber_line(const LayerSection& sec, int per_side) {
    // Both sides resampled uniformly in u. From each point of the first side (away from the
    // edges), along the inward normal, the centre whose distance to the second side equals its
    // distance to the first side's point.
    std::vector<Vec2> side_a, side_b;
    for (int i = 0; i <= per_side; ++i) {
        side_a.push_back(sec.at(static_cast<double>(i) / per_side));
        side_b.push_back(sec.at(2.0 - static_cast<double>(i) / per_side));
    }
    CamberLine out;
    for (int i = std::max(1, per_side / 50); i <= per_side - std::max(1, per_side / 50); ++i) {
        const Vec2 p = side_a[static_cast<std::size_t>(i)];
        const Vec2 tan = side_a[static_cast<std::size_t>(i + 1)] - side_a[static_cast<std::size_t>(i - 1)];
        const Vec2 nrm = Vec2(-tan.y(), tan.x()).normalized();  // left of travel: inside (ccw)
        const double r = inscribed_radius(p, nrm, side_b);
        if (!std::isfinite(r)) continue;
        out.points.push_back(p + r * nrm);
        out.radii.push_back(r);
    }
    return out;
}

SectionMetrics measure_section(const LayerSection& sec) {
    const LayerSurface& layer = sec.surface;
    SectionMetrics m;
    m.span = layer.span();
    const Vec2 le = sec.leading_edge(), te = sec.trailing_edge();

    m.r_min = std::numeric_limits<double>::infinity();
    m.r_max = -m.r_min;
    double a_min = m.r_min, a_max = -m.r_min;
    for (const Vec2& q : sec.points) {
        const Vec2 mer = layer.meridional_point(q.x());  // (z, r) or (x, z)
        const double r = mer.y(), axial = mer.x();
        m.r_min = std::min(m.r_min, r);
        m.r_max = std::max(m.r_max, r);
        a_min = std::min(a_min, axial);
        a_max = std::max(a_max, axial);
    }
    m.axial_chord = a_max - a_min;

    // Chord: the leading edge to trailing edge line's length in the surface metric, whose scale
    // r varies along m' (Simpson's rule).
    const int n = 64;
    double integral = 0.0;
    for (int i = 0; i <= n; ++i) {
        const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
        integral += w * layer.scale(le.x() + (te.x() - le.x()) * i / n);
    }
    m.chord = (te - le).norm() * integral / (3.0 * n);
    m.stagger = std::atan2(te.y() - le.y(), te.x() - le.x()) * rad2deg;

    // Developed plane at the centroid radius.
    const Vec2 c = polygon_centroid(sec.points);
    const double rc = layer.scale(c.x());
    auto developed = [&](const Vec2& q) { return Vec2(rc * (q.x() - c.x()), rc * (q.y() - c.y())); };
    const CamberLine cl = camber_line(sec);
    std::vector<Vec2> centres;
    double rmax = 0.0;
    for (std::size_t i = 0; i < cl.points.size(); ++i) {
        centres.push_back(developed(cl.points[i]));
        rmax = std::max(rmax, rc * cl.radii[i]);
    }
    m.max_thickness = 2.0 * rmax;

    // Circular arc fitted to the centres (Kasa's algebraic fit, in coordinates scaled by the
    // chord for conditioning); the camber-line angles are its tangent directions at the points
    // nearest the leading and trailing edges.
    const Vec2 dle = developed(le), dte = developed(te);
    const double L = std::max((dte - dle).norm(), 1e-300);
    Eigen::MatrixXd A(centres.size(), 3);
    Eigen::VectorXd rhs(centres.size());
    for (std::size_t i = 0; i < centres.size(); ++i) {
        const Vec2 q = centres[i] / L;
        A.row(i) << q.x(), q.y(), 1.0;
        rhs(i) = -q.squaredNorm();
    }
    const double chord_angle = std::atan2(dte.y() - dle.y(), dte.x() - dle.x());
    m.inlet_angle = m.exit_angle = chord_angle;
    if (centres.size() >= 3) {
        const Eigen::Vector3d x = A.colPivHouseholderQr().solve(rhs);
        const Vec2 o = Vec2(-x(0) / 2.0, -x(1) / 2.0);
        const double R2 = o.squaredNorm() - x(2);
        if (std::isfinite(R2) && R2 > 0.0 && std::sqrt(R2) < 1e3) {
            const Vec2 centre = o * L;
            const Vec2 ra = dle - centre, rb = dte - centre;
            const double dir = cross(ra, rb) > 0.0 ? 1.0 : -1.0;  // travel sense LE -> TE
            auto tangent_angle = [&](const Vec2& r) { return std::atan2(dir * r.x(), -dir * r.y()); };
            m.inlet_angle = tangent_angle(ra);
            m.exit_angle = tangent_angle(rb);
        }
    }
    m.inlet_angle *= rad2deg;
    m.exit_angle *= rad2deg;
    m.camber = m.inlet_angle - m.exit_angle;
    return m;
}

}  // namespace turbo
