#include "turbo/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace turbo {

double signed_area(const std::vector<Vec2>& polygon) {
    const std::size_t n = polygon.size();
    double twice = 0.0;
    for (std::size_t i = 0; i < n; ++i) twice += cross(polygon[i], polygon[(i + 1) % n]);
    return 0.5 * twice;
}

Vec2 polygon_centroid(const std::vector<Vec2>& polygon) {
    // Shift to the first point first: the products stay small and the result exact to round-off
    // for polygons far from the origin.
    const std::size_t n = polygon.size();
    const Vec2 o = polygon.front();
    double a2 = 0.0;
    Vec2 c(0.0, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
        const Vec2 p = polygon[i] - o, q = polygon[(i + 1) % n] - o;
        const double w = cross(p, q);
        a2 += w;
        c += w * (p + q);
    }
    return o + c / (3.0 * a2);
}

std::vector<double> ring_spacing(const std::vector<Vec2>& ring) {
    const std::size_t n = ring.size();
    std::vector<double> h(n);
    for (std::size_t i = 0; i < n; ++i)
        h[i] = 0.5 * ((ring[(i + 1) % n] - ring[i]).norm() + (ring[i] - ring[(i + n - 1) % n]).norm());
    return h;
}

double point_segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
    const Vec2 ab = b - a;
    const double len2 = ab.squaredNorm();
    double f = len2 > 0.0 ? (p - a).dot(ab) / len2 : 0.0;
    f = std::clamp(f, 0.0, 1.0);
    return (a + f * ab - p).norm();
}

// A line that advances in x is searched outward from p's x and stops where the segments' x
// alone is farther than the nearest found; any other, segment by segment. A segment whose y range
// alone is farther is passed over.
double periodic_polyline_distance(const Vec2& p, const std::vector<Vec2>& line, double period) {
    const std::size_t n = line.size();
    double best2 = std::numeric_limits<double>::infinity();  // squared
    auto visit = [&](std::size_t j) {
        for (const double shift : {0.0, period}) {
            const Vec2 a(line[j].x(), line[j].y() + shift), ab = line[j + 1] - line[j];
            const double lo = std::min(a.y(), a.y() + ab.y()), hi = std::max(a.y(), a.y() + ab.y());
            const double dy = p.y() < lo ? lo - p.y() : p.y() > hi ? p.y() - hi : 0.0;
            if (dy * dy * (1.0 - 1e-12) >= best2) continue;
            const double len2 = ab.squaredNorm();
            const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
            best2 = std::min(best2, (a + t * ab - p).squaredNorm());
        }
    };
    if (n < 2) return std::sqrt(best2);
    bool forward = true;
    for (std::size_t j = 0; j + 1 < n && forward; ++j) forward = line[j].x() <= line[j + 1].x();
    if (!forward) {
        for (std::size_t j = 0; j + 1 < n; ++j) visit(j);
        return std::sqrt(best2);
    }
    // Segment j spans x in [line[j].x, line[j + 1].x]: first the one at p's x, then outward. (The
    // margins allow for a closest point computed an ulp beyond its segment's end.)
    auto beyond = [&](double dx) { return dx > 0.0 && dx * dx * (1.0 - 1e-12) > best2; };
    const auto at =
        std::upper_bound(line.begin(), line.end(), p.x(), [](double x, const Vec2& v) { return x < v.x(); });
    const std::size_t start =
        std::min(n - 2, static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, at - line.begin() - 1)));
    for (std::size_t j = start + 1; j-- > 0;) {
        if (beyond(p.x() - line[j + 1].x())) break;
        visit(j);
    }
    for (std::size_t j = start + 1; j + 1 < n; ++j) {
        if (beyond(line[j].x() - p.x())) break;
        visit(j);
    }
    return std::sqrt(best2);
}

namespace {
int orientation(const Vec2& a, const Vec2& b, const Vec2& c) {
    const double d = cross(b - a, c - a);
    return (d > 0.0) - (d < 0.0);
}
bool on_segment(const Vec2& a, const Vec2& b, const Vec2& p) {
    return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) && std::min(a.y(), b.y()) <= p.y() &&
           p.y() <= std::max(a.y(), b.y());
}
}  // namespace

bool segments_intersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
    const int o1 = orientation(a, b, c), o2 = orientation(a, b, d);
    const int o3 = orientation(c, d, a), o4 = orientation(c, d, b);
    if (o1 != o2 && o3 != o4) return true;
    return (o1 == 0 && on_segment(a, b, c)) || (o2 == 0 && on_segment(a, b, d)) || (o3 == 0 && on_segment(c, d, a)) ||
           (o4 == 0 && on_segment(c, d, b));
}

namespace {

struct Seg {
    Vec2 a, b;
    std::size_t id;
    int owner;
    double lo() const { return std::min(a.x(), b.x()); }
    double hi() const { return std::max(a.x(), b.x()); }
};

// Calls visit(s, t) for every pair of segments whose x ranges overlap, sweeping in x; stops
// early when visit returns true.
template <class Visit>
void sweep(std::vector<Seg>& segs, Visit&& visit) {
    std::sort(segs.begin(), segs.end(), [](const Seg& s, const Seg& t) {
        return s.lo() < t.lo() || (s.lo() == t.lo() && (s.owner < t.owner || (s.owner == t.owner && s.id < t.id)));
    });
    std::vector<const Seg*> active;
    for (const Seg& s : segs) {
        const double x = s.lo();
        active.erase(std::remove_if(active.begin(), active.end(), [&](const Seg* t) { return t->hi() < x; }),
                     active.end());
        for (const Seg* t : active)
            if (visit(*t, s)) return;
        active.push_back(&s);
    }
}

std::vector<Seg> edges_of(const std::vector<Vec2>& polygon, int owner, bool closed = true) {
    std::vector<Seg> segs;
    const std::size_t n = polygon.size();
    for (std::size_t i = 0; i + (closed ? 0 : 1) < n; ++i) segs.push_back({polygon[i], polygon[(i + 1) % n], i, owner});
    return segs;
}

}  // namespace

std::optional<std::pair<std::size_t, std::size_t>> find_self_intersection(const std::vector<Vec2>& polygon) {
    const std::size_t n = polygon.size();
    if (n < 4) return std::nullopt;
    if (n <= 32) {
        // Small rings (the smoother's submeshes, hundreds of millions of calls): every pair, no
        // allocation. The sweep below visits every pair whose x ranges overlap, which every
        // intersecting pair does, so both report the same first pair.
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t j = i + 2; j < n; ++j) {
                if (i == 0 && j == n - 1) continue;  // neighbours share a point
                if (segments_intersect(polygon[i], polygon[(i + 1) % n], polygon[j], polygon[(j + 1) % n]))
                    return std::pair<std::size_t, std::size_t>{i, j};
            }
        return std::nullopt;
    }
    std::vector<Seg> segs = edges_of(polygon, 0);
    std::optional<std::pair<std::size_t, std::size_t>> best;
    sweep(segs, [&](const Seg& s, const Seg& t) {
        const std::size_t d = s.id > t.id ? s.id - t.id : t.id - s.id;
        if (d == 1 || d == n - 1) return false;  // neighbours share a point
        if (segments_intersect(s.a, s.b, t.a, t.b)) {
            const std::pair<std::size_t, std::size_t> hit{std::min(s.id, t.id), std::max(s.id, t.id)};
            if (!best || hit < *best) best = hit;
        }
        return false;
    });
    return best;
}

namespace {
// The even-odd crossing rule of point_in_polygon for one edge.
bool crosses(const Vec2& p, const Vec2& a, const Vec2& b) {
    return (a.y() > p.y()) != (b.y() > p.y()) && p.x() < a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
}
}  // namespace

bool point_in_polygon(const Vec2& p, const std::vector<Vec2>& polygon) {
    bool in = false;
    const std::size_t n = polygon.size();
    for (std::size_t i = 0, j = n - 1; i < n; j = i++)
        if (crosses(p, polygon[i], polygon[j])) in = !in;
    return in;
}

PolygonQuery::PolygonQuery(std::vector<Vec2> polygon) : poly_(std::move(polygon)) {
    const std::size_t n = poly_.size();
    if (n == 0) return;
    double lo = poly_[0].y(), hi = lo;
    for (const Vec2& q : poly_) {
        lo = std::min(lo, q.y());
        hi = std::max(hi, q.y());
    }
    const std::size_t bands = std::max<std::size_t>(1, n / 4);
    y0_ = lo;
    dy_ = hi > lo ? (hi - lo) / static_cast<double>(bands) : 1.0;
    bands_.assign(bands, {});
    auto band = [&](double y) {
        return static_cast<std::size_t>(std::clamp((y - y0_) / dy_, 0.0, static_cast<double>(bands - 1)));
    };
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
        const std::size_t bi = band(poly_[i].y()), bj = band(poly_[j].y());
        for (std::size_t k = std::min(bi, bj); k <= std::max(bi, bj); ++k) bands_[k].push_back(i);
    }
}

bool PolygonQuery::inside(const Vec2& p) const {
    if (bands_.empty() || !(p.y() >= y0_) || !(p.y() <= y0_ + dy_ * static_cast<double>(bands_.size()))) return false;
    const std::size_t k =
        static_cast<std::size_t>(std::clamp((p.y() - y0_) / dy_, 0.0, static_cast<double>(bands_.size() - 1)));
    bool in = false;
    const std::size_t n = poly_.size();
    for (const std::size_t i : bands_[k])
        if (crosses(p, poly_[i], poly_[i == 0 ? n - 1 : i - 1])) in = !in;
    return in;
}

bool polygons_overlap(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
    if (a.empty() || b.empty()) return false;
    std::vector<Seg> segs = edges_of(a, 0), sb = edges_of(b, 1);
    segs.insert(segs.end(), sb.begin(), sb.end());
    bool hit = false;
    sweep(segs, [&](const Seg& s, const Seg& t) {
        hit = s.owner != t.owner && segments_intersect(s.a, s.b, t.a, t.b);
        return hit;
    });
    return hit || point_in_polygon(a.front(), b) || point_in_polygon(b.front(), a);
}

bool polyline_crosses(const std::vector<Vec2>& open, const std::vector<Vec2>& polygon) {
    if (open.size() < 2 || polygon.empty()) return false;
    std::vector<Seg> segs = edges_of(open, 0, false), sb = edges_of(polygon, 1);
    segs.insert(segs.end(), sb.begin(), sb.end());
    bool hit = false;
    sweep(segs, [&](const Seg& s, const Seg& t) {
        hit = s.owner != t.owner && segments_intersect(s.a, s.b, t.a, t.b);
        return hit;
    });
    return hit;
}

std::pair<std::size_t, std::size_t> farthest_pair(const std::vector<Vec2>& points) {
    // The farthest pair lies on the convex hull (Andrew's monotone chain); the hull of a blade
    // section is much smaller than the section, so the quadratic search over it is cheap.
    const std::size_t n = points.size();
    std::vector<std::size_t> idx(n);
    std::iota(idx.begin(), idx.end(), 0);
    std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
        return points[a].x() < points[b].x() || (points[a].x() == points[b].x() && points[a].y() < points[b].y());
    });
    std::vector<std::size_t> hull;
    auto turn = [&](std::size_t o, std::size_t a, std::size_t b) {
        return cross(points[a] - points[o], points[b] - points[o]);
    };
    for (int pass = 0; pass < 2; ++pass) {
        const std::size_t start = hull.size();
        for (std::size_t k = 0; k < n; ++k) {
            const std::size_t i = pass == 0 ? idx[k] : idx[n - 1 - k];
            while (hull.size() >= start + 2 && turn(hull[hull.size() - 2], hull.back(), i) <= 0.0) hull.pop_back();
            hull.push_back(i);
        }
        hull.pop_back();
    }
    if (hull.size() < 2) hull = {idx.front(), idx.back()};
    std::pair<std::size_t, std::size_t> best{0, 0};
    double d2 = -1.0;
    for (std::size_t a = 0; a < hull.size(); ++a)
        for (std::size_t b = a + 1; b < hull.size(); ++b) {
            const double d = (points[hull[a]] - points[hull[b]]).squaredNorm();
            if (d > d2) {
                d2 = d;
                best = {std::min(hull[a], hull[b]), std::max(hull[a], hull[b])};
            }
        }
    return best;
}

}  // namespace turbo
