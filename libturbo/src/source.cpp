#include "turbo/source.h"

#include "parallel.h"
#include "source_mesh.h"
#include "turbo/error.h"
#include "turbo/quality.h"
#include "turbo/section_metrics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <sstream>

namespace turbo {

namespace {

constexpr double pi = 3.14159265358979323846;
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

std::string fmt(double v) {
    std::ostringstream os;
    os.precision(6);
    os << v;
    return os.str();
}

std::string on_layer(int k, double span) { return "layer " + std::to_string(k) + " (span " + fmt(span) + ")"; }

// Cumulative arc lengths of an open polyline.
std::vector<double> arc_lengths(const std::vector<Vec2>& line) {
    std::vector<double> s(line.size(), 0.0);
    for (std::size_t i = 1; i < line.size(); ++i) s[i] = s[i - 1] + (line[i] - line[i - 1]).norm();
    return s;
}

// The point at arc-length fraction f of an open polyline.
Vec2 at_fraction(const std::vector<Vec2>& line, const std::vector<double>& s, double f) {
    if (f <= 0.0) return line.front();
    if (f >= 1.0) return line.back();
    const double target = f * s.back();
    const std::size_t i =
        std::min<std::size_t>(std::upper_bound(s.begin(), s.end(), target) - s.begin() - 1, line.size() - 2);
    const double g = (target - s[i]) / (s[i + 1] - s[i]);
    return line[i] + g * (line[i + 1] - line[i]);
}

// Interior node fractions (0 and 1 excluded) along an open polyline that equidistribute 1/h.
std::vector<double> graded_fractions(const std::vector<Vec2>& line, const std::function<double(const Vec2&)>& h,
                                     int min_segments) {
    const std::vector<double> s = arc_lengths(line);
    const int samples = 2000;
    std::vector<double> cum(samples + 1, 0.0);
    double prev = 1.0 / h(line.front());
    for (int i = 1; i <= samples; ++i) {
        const double cur = 1.0 / h(at_fraction(line, s, static_cast<double>(i) / samples));
        cum[static_cast<std::size_t>(i)] =
            cum[static_cast<std::size_t>(i - 1)] + 0.5 * (prev + cur) * s.back() / samples;
        prev = cur;
    }
    const int n = std::max(min_segments, static_cast<int>(std::lround(cum.back())));
    std::vector<double> f;
    std::size_t j = 0;
    for (int k = 1; k < n; ++k) {
        const double target = cum.back() * k / n;
        while (cum[j + 1] < target) ++j;
        const double g = (target - cum[j]) / (cum[j + 1] - cum[j]);
        f.push_back((static_cast<double>(j) + g) / samples);
    }
    return f;
}

// Per layer: the section, its O-grid, the inlet and outlet lines and the lower periodic rib.
struct LayerPlan {
    LayerSection section;
    OGridBlock ogrid;
    double m_in = 0.0, m_out = 0.0;
    std::vector<Vec2> lower;  // from the inlet to the outlet
    std::vector<double> lower_s;
    std::size_t le = 1, te = 0;  // lower[le], lower[te]: where the rib passes the leading and trailing edges
    std::vector<double> gap{};   // per O-grid ring node: its distance to the nearer periodic rib
};

// A rib and the indices of its points abreast of the leading and trailing edges, which split it
// into its three pieces.
struct Rib {
    std::vector<Vec2> points;
    std::size_t le = 1, te = 0;
};

// The lower periodic rib: the camber line shifted half a period down, continued straight to
// the inlet and outlet along the camber-line angles at the edges (limited to `limit`).
Rib periodic_rib(const LayerSection& sec, double m_in, double m_out, double period, double limit, double smoothing,
                 int k) {
    std::vector<Vec2> camber = camber_line(sec, 100).points;
    if (camber.size() < 8) throw MeshingError(on_layer(k, sec.surface.span()) + ": no camber line found");
    // The camber line must advance downstream. The centres of inscribed circles of a thick,
    // strongly cambered section can turn back close to an edge (where the circles shrink into
    // the edge's own circle) although the section's sides still advance: such end pieces, up to
    // a fifth of the line at each end, are cut off and the straight continuation starts where
    // the line still advances. A line that turns back farther in is not followed.
    {
        const std::size_t m = camber.size(), mid = m / 2;
        std::size_t a = mid, b = mid;
        while (a > 0 && camber[a - 1].x() < camber[a].x()) --a;
        while (b + 1 < m && camber[b + 1].x() > camber[b].x()) ++b;
        if (5 * a > m || 5 * (m - 1 - b) > m || b - a + 1 < 8)
            // A valid blade the method cannot mesh (exit 2, not bad input).
            throw MeshingError(on_layer(k, sec.surface.span()) +
                               ": the camber line turns back upstream; the periodic "
                               "boundaries cannot follow it");
        camber.erase(camber.begin() + static_cast<std::ptrdiff_t>(b) + 1, camber.end());
        camber.erase(camber.begin(), camber.begin() + static_cast<std::ptrdiff_t>(a));
    }
    const std::size_t n = camber.size();
    const Vec2 le = camber.front(), te = camber.back();
    if (!(sec.leading_edge().x() > m_in) || !(sec.trailing_edge().x() < m_out))
        throw InvalidInputError(on_layer(k, sec.surface.span()) + ": the inlet or outlet cuts the blade");
    auto direction = [&](const Vec2& d) {
        const double a = std::clamp(std::atan2(d.y(), d.x()), -limit, limit);
        return Vec2(std::cos(a), std::sin(a));
    };
    const Vec2 din = direction(camber[3] - camber[0]);
    const Vec2 dout = direction(camber[n - 1] - camber[n - 4]);
    std::vector<Vec2> line;
    Vec2 start = le - din * ((le.x() - m_in) / din.x());
    start.x() = m_in;
    Vec2 end = te + dout * ((m_out - te.x()) / dout.x());
    end.x() = m_out;
    line.push_back(start);
    line.insert(line.end(), camber.begin(), camber.end());
    line.push_back(end);
    for (Vec2& p : line) p.y() -= 0.5 * period;
    if (!(smoothing > 0.0)) return Rib{line, 1, line.size() - 2};
    // theta(m') smoothed by a Gaussian of width `smoothing` x the blade's extent in m', the
    // polyline extended along its straight end parts: straight parts longer than three widths
    // keep their ends, the kinks where the camber line meets them round off.
    const double sigma = smoothing * (te.x() - le.x());
    // theta on the polyline (which advances in m') at m, from segment \p seg on: m never lies
    // before line[seg] (the calls come in increasing m), and seg moves on to the last point
    // at or before m.
    auto theta_at = [&](double m, std::size_t& seg) {
        if (m <= line.front().x()) {
            const Vec2 d = line[1] - line[0];
            return line[0].y() + d.y() / d.x() * (m - line[0].x());
        }
        if (m >= line.back().x()) {
            const Vec2 d = line[line.size() - 1] - line[line.size() - 2];
            return line.back().y() + d.y() / d.x() * (m - line.back().x());
        }
        while (line[seg + 1].x() <= m) ++seg;
        const Vec2& b = line[seg + 1];
        const Vec2& a = line[seg];
        return a.y() + (b.y() - a.y()) * (m - a.x()) / (b.x() - a.x());
    };
    // Sampled uniformly in m' on each of the three pieces (about 400 points in all), the
    // pieces meeting abreast of the leading and trailing edges as before.
    constexpr int taps = 60;
    std::array<double, 2 * taps + 1> offset, weight;  // per tap: in widths, and its weight
    for (int j = -taps; j <= taps; ++j) {
        const double u = 3.0 * j / taps;
        offset[static_cast<std::size_t>(j + taps)] = u;
        weight[static_cast<std::size_t>(j + taps)] = std::exp(-0.5 * u * u);
    }
    // The first tap's segment, kept from one sample to the next (their m increases).
    std::size_t first_seg = 0;
    auto smoothed = [&](double m) {
        double sum = 0.0, total = 0.0;
        std::size_t seg = first_seg;
        for (std::size_t j = 0; j < offset.size(); ++j) {
            sum += weight[j] * theta_at(m + offset[j] * sigma, seg);
            total += weight[j];
            if (j == 0) first_seg = seg;
        }
        return Vec2(m, sum / total);
    };
    Rib rib;
    const double ends[4] = {m_in, le.x(), te.x(), m_out};
    rib.points.push_back(smoothed(m_in));
    for (int piece = 0; piece < 3; ++piece) {
        const double a = ends[piece], b = ends[piece + 1];
        const int n = std::max(4, static_cast<int>(std::lround(400.0 * (b - a) / (m_out - m_in))));
        for (int i = 1; i <= n; ++i) rib.points.push_back(smoothed(i == n ? b : a + (b - a) * i / n));
        if (piece == 0) rib.le = rib.points.size() - 1;
        if (piece == 1) rib.te = rib.points.size() - 1;
    }
    return rib;
}

std::vector<Vec2> ring_of(const OGridBlock& g) {
    std::vector<Vec2> r;
    for (int i = 0; i < g.ni; ++i) r.push_back(g.at(i, g.nj - 1));
    return r;
}

// Source-mesh boundary and size field on the source layer for one far-field size.
struct Boundary {
    std::vector<double> lower_f;            // interior node fractions along the periodic ribs
    std::vector<double> inlet_f, outlet_f;  // interior node fractions from the lower corner up
};

// Source meshes of more interior nodes than this are numbered along a Hilbert curve (below).
constexpr std::size_t hilbert_order_above = 5000;

// A point's place along a Hilbert curve through the square around the bounding box of
// \p points, on a grid of 2^16 by 2^16 cells (points in one cell share the key).
class HilbertKey {
public:
    explicit HilbertKey(const std::vector<Vec2>& points) {
        if (!points.empty()) lo_ = hi_ = points.front();
        for (const Vec2& p : points) {
            lo_ = lo_.cwiseMin(p);
            hi_ = hi_.cwiseMax(p);
        }
        const double size = (hi_ - lo_).maxCoeff();
        scale_ = size > 0.0 && std::isfinite((n - 1) / size) ? (n - 1) / size : 0.0;
    }
    std::uint64_t operator()(const Vec2& p) const {
        auto cell = [&](double v, double lo) {  // NaN (and a box too small to scale) to cell 0
            const double t = std::floor((v - lo) * scale_);
            return static_cast<std::uint32_t>(t >= 0.0 ? std::min(t, static_cast<double>(n - 1)) : 0.0);
        };
        std::uint32_t x = cell(p.x(), lo_.x()), y = cell(p.y(), lo_.y());
        std::uint64_t d = 0;
        for (std::uint32_t s = n / 2; s > 0; s /= 2) {
            const std::uint32_t rx = (x & s) != 0, ry = (y & s) != 0;
            d += static_cast<std::uint64_t>(s) * s * ((3 * rx) ^ ry);
            if (ry == 0) {  // the quadrant's curve turned, so that the pieces join
                if (rx == 1) {
                    x = n - 1 - x;
                    y = n - 1 - y;
                }
                std::swap(x, y);
            }
        }
        return d;
    }

private:
    static constexpr std::uint32_t n = 1u << 16;
    Vec2 lo_ = Vec2::Zero(), hi_ = Vec2::Zero();
    double scale_ = 0.0;
};

// The closest point of an open polyline to \p p, as an arc-length fraction of it.
double fraction_on(const std::vector<Vec2>& line, const std::vector<double>& s, const Vec2& p) {
    double best = 1e300, f = 0.0;
    for (std::size_t i = 0; i + 1 < line.size(); ++i) {
        const Vec2 d = line[i + 1] - line[i];
        const double len2 = d.squaredNorm();
        const double t = std::clamp((p - line[i]).dot(d) / len2, 0.0, 1.0);
        const double dist = (line[i] + t * d - p).norm();
        if (dist < best) {
            best = dist;
            f = (s[i] + t * std::sqrt(len2)) / s.back();
        }
    }
    return f;
}

// A rib's leading- and trailing-edge points as arc-length fractions of it: the ends of its
// camber part.
std::pair<double, double> piece_ends(const LayerPlan& p) {
    const double total = p.lower_s.back();
    return std::pair{p.lower_s[p.le] / total, p.lower_s[p.te] / total};
}

// What a point of the planar mesh is, from its index. The outer polygon's layout: [0]
// inlet-lower corner, [1..np] lower rib, [np+1] outlet-lower corner, outlet nodes,
// outlet-upper corner, upper rib (reversed), inlet-upper corner, inlet nodes (reversed); then
// the ring; then points added on outer segments (mesh.segment) or inside.
struct OuterLayout {
    enum Kind { k_lower, k_upper, k_inlet, k_outlet, k_corner, k_ring, k_interior };
    OuterLayout(int n_outer_, int ni_, const Boundary& bnd)
        : n_outer(n_outer_),
          ni(ni_),
          np0(static_cast<int>(bnd.lower_f.size())),
          nout0(static_cast<int>(bnd.outlet_f.size())),
          c_out_lo(np0 + 1),
          c_out_up(np0 + 2 + nout0),
          c_in_up(c_out_up + np0 + 1) {}
    Kind kind_of_segment(int seg) const {
        if (seg <= np0) return k_lower;
        if (seg < c_out_up) return k_outlet;
        if (seg < c_in_up) return k_upper;
        return k_inlet;
    }
    Kind kind_of(int i, const std::vector<int>& segment) const {
        if (i == c_in_lo || i == c_out_lo || i == c_out_up || i == c_in_up) return k_corner;
        if (i < n_outer) {
            if (i <= np0) return k_lower;
            if (i < c_out_up) return k_outlet;
            if (i < c_in_up) return k_upper;
            return k_inlet;
        }
        if (i < n_outer + ni) return k_ring;
        const int seg = segment[static_cast<std::size_t>(i)];
        return seg < 0 ? k_interior : kind_of_segment(seg);
    }
    int n_outer, ni, np0, nout0;
    int c_in_lo = 0, c_out_lo, c_out_up, c_in_up;
};

// The planar mesh's boundary nodes by side, each with its place along the side (the lower rib's
// and the upper rib's arc-length fractions, the inlet's and the outlet's fractions of a pitch).
struct Sides {
    std::vector<std::pair<double, int>> lower, upper, inlet, outlet;
};

// The options' ranges, checked before anything is built.
void check_source_options(const SourceOptions& o) { validate(o); }

// build_source's steps: every layer's plan (section, O-grid, ribs), the source mesh on the
// source layer, then the stack of it. run() is the outline.
class SourceBuilder {
public:
    SourceBuilder(const BladeSurface& blade, const SourceOptions& o, SourceReport& rep);
    LayerStack run();

private:
    // Every layer's plan.
    void choose_source_layer();
    void plan_layers();
    void plan_ogrids();
    std::string build_ogrids(bool resolved);
    std::vector<OGridHeights> plan_heights(const std::vector<Vec2>& wall, const std::vector<double>& width);
    void place_inlet_outlet();
    void plan_ribs();
    void check_squeeze();
    // The source mesh.
    void prepare_size();
    double size_at(const Vec2& x) const;
    void find_hole_seed();
    int build(double hf);
    void outer_polygon();
    void pair_ribs(detail::PlanarDomain& dom) const;
    void add_apexes(detail::PlanarDomain& dom) const;
    void search_far_size();
    // The stack.
    LayerStack make_stack();
    std::string settings() const;
    Sides classify(const OuterLayout& layout) const;
    void add_ribs(LayerStack& stack, std::vector<int>& vmap, const Sides& sides) const;
    void add_inlet_outlet(LayerStack& stack, std::vector<int>& vmap, const Sides& sides) const;
    void add_corners(LayerStack& stack, std::vector<int>& vmap, const OuterLayout& layout) const;
    std::optional<HilbertKey> add_interior(LayerStack& stack, std::vector<int>& vmap, const OuterLayout& layout) const;
    void add_faces(LayerStack& stack, const std::vector<int>& vmap, const std::optional<HilbertKey>& key) const;
    void report_source_mesh();
    const LayerPlan& source_plan() const { return plan[static_cast<std::size_t>(src)]; }

    const BladeSurface& blade;
    const SourceOptions& o;
    SourceReport& rep;
    const std::vector<double> spans;
    const int L;
    int src = 0;
    const Blade& b;
    const double period;
    std::vector<LayerPlan> plan;
    double le_axial = 1e300, te_axial = -1e300, axial_chord = 0.0;
    double z_in = 0.0, z_out = 0.0;
    // The source mesh and its size function.
    std::vector<Vec2> ring;
    const int ni;
    int nj;           // set by plan_ogrids (automatic with OGridOptions::nj = 0)
    OGridOptions og;  // o.ogrid with nj set
    std::vector<double> spacing;
    std::vector<double> chord;  // per layer, metres
    std::string heights_note, yplus_note;
    std::vector<OGridQuality> ogrid_q;  // per layer, of the O-grids build_ogrids made
    const double grading;
    double h_far = 0.0;
    std::vector<int> by_m;
    double s_min = 0.0, s_max = 0.0;
    std::function<double(const Vec2&)> size, size_periodic;
    std::vector<Vec2> inlet_line, outlet_line;
    Vec2 hole_seed = Vec2(0.0, 0.0);  // a point inside the blade marks the hole
    Boundary bnd;
    detail::PlanarMesh mesh;
    std::vector<Vec2> outer;
    bool relaxed = false;  // the refinement fell back to the 20.7 deg bound
};

// The endwall clustering: as given, or with yplus and none given, the first layer spacing
// equal to the first cell (the source layer's chord times yplus_first_cell) over the span at
// mid-chord, with a note.
double endwall_cluster(const BladeSurface& blade, const SourceOptions& o, SourceReport& rep) {
    if (!(o.ogrid.yplus > 0.0) || o.cluster != 0.0 || o.layers < 2) return o.cluster;
    const LayerSection mid = blade.section(o.tuning.source_span);
    const Vec2 le = mid.leading_edge(), te = mid.trailing_edge();
    const double chord = (te - le).norm() * mid.surface.scale(0.5 * (le.x() + te.x()));
    const double cell = yplus_first_cell(o.ogrid.yplus, o.ogrid.reynolds) * chord;
    const LayerSection hub = blade.section(0.0), shroud = blade.section(1.0);
    const Vec2 a = hub.surface.meridional_point(hub.at(0.5).x()),
               c = shroud.surface.meridional_point(shroud.at(0.5).x());
    const double cluster = std::min(cell / (c - a).norm(), 1.0 / (o.layers - 1));
    rep.notes.push_back("the layers cluster at both endwalls to the first cell: first spacing " + fmt(cluster) +
                        " of the span (" + fmt((c - a).norm()) + " m at mid-chord); --cluster sets it");
    return cluster;
}

SourceBuilder::SourceBuilder(const BladeSurface& blade_, const SourceOptions& o_, SourceReport& rep_)
    : blade(blade_),
      o(o_),
      rep(rep_),
      spans(layer_spans(o_.layers, endwall_cluster(blade_, o_, rep_))),
      L(o_.layers),
      b(blade_.blade()),
      period(blade_.meridional().period()),
      ni(o_.ogrid.ni),
      nj(o_.ogrid.nj),
      og(o_.ogrid),
      grading(o_.tuning.grading) {}

LayerStack SourceBuilder::run() {
    choose_source_layer();
    plan_layers();
    place_inlet_outlet();
    plan_ribs();
    check_squeeze();
    prepare_size();
    find_hole_seed();
    search_far_size();
    LayerStack stack = make_stack();
    report_source_mesh();
    return stack;
}

void SourceBuilder::choose_source_layer() {
    for (int k = 1; k < L; ++k)
        if (std::abs(spans[k] - o.tuning.source_span) < std::abs(spans[src] - o.tuning.source_span)) src = k;
    if (std::abs(spans[src] - o.tuning.source_span) > 1e-12)
        rep.notes.push_back("the source mesh is built on the nearest layer, " + on_layer(src, spans[src]));
    rep.source_layer = src;
}

// Sections of every layer, then their O-grids (plan_ogrids); their quality and axial extent
// gathered in layer order.
void SourceBuilder::plan_layers() {
    std::vector<std::optional<LayerPlan>> made(static_cast<std::size_t>(L));
    chord.assign(static_cast<std::size_t>(L), 0.0);
    std::vector<std::pair<double, double>> extent(static_cast<std::size_t>(L));  // axial: foremost, aftmost
    detail::parallel_for(L, o.threads, [&](int k) {
        const auto i = static_cast<std::size_t>(k);
        made[i].emplace(LayerPlan{blade.section(spans[k]), {}, 0.0, 0.0, {}, {}});
        const LayerSection& section = made[i]->section;
        const Vec2 le = section.leading_edge(), te = section.trailing_edge();
        chord[i] = (te - le).norm() * section.surface.scale(0.5 * (le.x() + te.x()));
        double lo = 1e300, hi = -1e300;
        for (const Vec2& q : section.points) {
            const double z = section.surface.meridional_point(q.x()).x();
            lo = std::min(lo, z);
            hi = std::max(hi, z);
        }
        extent[i] = {lo, hi};
    });
    plan.reserve(static_cast<std::size_t>(L));
    for (int k = 0; k < L; ++k) {
        plan.push_back(std::move(*made[static_cast<std::size_t>(k)]));
        const auto [lo, hi] = extent[static_cast<std::size_t>(k)];
        le_axial = std::min(le_axial, lo);
        te_axial = std::max(te_axial, hi);
        axial_chord = std::max(axial_chord, hi - lo);
    }
    made.clear();
    plan_ogrids();
}

// The O-grids: the wall nodes spaced by the monitor (each layer its own), kept if every layer's
// O-grid meets the quad limits and the layers are evenly spaced; otherwise (or as tuning.wall
// says) resolved, one set of parameters for every layer. (Each layer's own monitor moves a wall
// node along the wall by up to a few microns from its neighbour's: nothing beside a layer step
// of a percent of the span, a fold beside layers clustered to microns at an endwall.) A fold is
// reported for the lowest layer that folds.
void SourceBuilder::plan_ogrids() {
    const WallSpacing choice = o.ogrid.tuning.wall == WallSpacing::automatic && !evenly_spaced(spans)
                                   ? WallSpacing::resolved
                                   : o.ogrid.tuning.wall;
    const std::string monitor_fold = choice == WallSpacing::resolved ? std::string() : build_ogrids(false);
    const bool monitor_ok = choice != WallSpacing::resolved && monitor_fold.empty() &&
                            std::all_of(ogrid_q.begin(), ogrid_q.end(), ogrid_meets_limits);
    rep.ogrid_wall = "monitor";
    if (choice == WallSpacing::monitor || (choice == WallSpacing::automatic && monitor_ok)) {
        if (!monitor_fold.empty()) throw MeshingError(monitor_fold);
    } else {
        rep.ogrid_wall = "resolved";
        const std::string fold = build_ogrids(true);
        if (!fold.empty()) throw MeshingError(fold);
    }
    for (int k = 0; k < L; ++k) {
        const OGridQuality& q = ogrid_q[static_cast<std::size_t>(k)];
        rep.ogrid_min_angle = k == 0 ? q.min_angle : std::min(rep.ogrid_min_angle, q.min_angle);
        rep.ogrid_max_angle = k == 0 ? q.max_angle : std::max(rep.ogrid_max_angle, q.max_angle);
        rep.ogrid_min_jacobian_ratio =
            k == 0 ? q.min_jacobian_ratio : std::min(rep.ogrid_min_jacobian_ratio, q.min_jacobian_ratio);
        const OGridBlock& g = plan[static_cast<std::size_t>(k)].ogrid;
        rep.ogrid_wall_turn = std::max(rep.ogrid_wall_turn, wall_turn({g.nodes.begin(), g.nodes.begin() + g.ni}));
    }
    if (!yplus_note.empty()) rep.notes.push_back(yplus_note);
    if (!heights_note.empty()) rep.notes.push_back(heights_note);
    if (rep.ogrid_wall_turn > 2.0 * o.ogrid.tuning.wall_turn && o.ogrid.tuning.clustering > 0.0 &&
        rep.ogrid_wall == "resolved")
        rep.notes.push_back("the blade's wall turns by up to " + fmt(rep.ogrid_wall_turn) +
                            " degrees at one O-grid wall node: more nodes round the blade (--ogrid NIxNJ) resolve "
                            "its edges better");
}

// Every layer's wall nodes (resolved: from one set of parameters), heights and O-grid, in
// parallel, with their quality (ogrid_q); the message of the lowest layer whose O-grid folds,
// or empty.
std::string SourceBuilder::build_ogrids(bool resolved) {
    std::vector<std::vector<Vec2>> walls(static_cast<std::size_t>(L));
    std::vector<double> width(static_cast<std::size_t>(L));
    std::vector<double> u;
    if (resolved) {
        std::vector<const LayerSection*> sections;
        for (const LayerPlan& p : plan) sections.push_back(&p.section);
        u = ogrid_wall_parameters(sections, o.ogrid);
    }
    detail::parallel_for(L, o.threads, [&](int k) {
        const auto i = static_cast<std::size_t>(k);
        const LayerSection& section = plan[i].section;
        walls[i] = resolved ? ogrid_wall(section, u) : ogrid_wall_monitor(section, o.ogrid);
        width[i] = passage_width(section, walls[i], period);
    });
    const std::vector<OGridHeights> heights = plan_heights(walls[static_cast<std::size_t>(src)], width);
    std::vector<std::string> fold(static_cast<std::size_t>(L));
    ogrid_q.assign(static_cast<std::size_t>(L), OGridQuality{});
    detail::parallel_for(L, o.threads, [&](int k) {
        const auto i = static_cast<std::size_t>(k);
        try {
            plan[i].ogrid = build_ogrid(plan[i].section, walls[i], heights[i], og, k);
            ogrid_q[i] = ogrid_quality(plan[i].ogrid);
        } catch (const MeshingError& e) {
            fold[i] = e.what();
        }
    });
    for (const std::string& f : fold)
        if (!f.empty()) return f;
    return std::string();
}

// Every layer's heights: the first cell relative to the layer's chord (or in metres), the
// thickness held to tuning.width_factor of the narrowest passage over the layers, the outer
// cells to tuning.outer_size of the source layer's median wall spacing.
std::vector<OGridHeights> SourceBuilder::plan_heights(const std::vector<Vec2>& wall, const std::vector<double>& width) {
    const int narrow = static_cast<int>(std::min_element(width.begin(), width.end()) - width.begin());
    rep.passage_width = width[static_cast<std::size_t>(narrow)];
    rep.passage_width_layer = narrow;
    const double median = median_wall_spacing(source_plan().section, wall);
    const double max_thickness = o.ogrid.tuning.width_factor * rep.passage_width;
    const std::string where = on_layer(narrow, spans[narrow]);
    std::vector<OGridHeights> heights;
    double cf = 0.0;
    const double yplus_cell = o.ogrid.yplus > 0.0 ? yplus_first_cell(o.ogrid.yplus, o.ogrid.reynolds, &cf) *
                                                        chord[static_cast<std::size_t>(src)]
                                                  : 0.0;
    for (int k = 0; k < L; ++k) {
        const double h1 = o.ogrid.yplus > 0.0           ? yplus_cell
                          : o.ogrid.first_cell_absolute ? o.ogrid.first_cell
                                                        : o.ogrid.first_cell * chord[static_cast<std::size_t>(k)];
        heights.push_back(plan_ogrid_heights(h1, o.ogrid, max_thickness, median, where));
    }
    nj = og.nj = static_cast<int>(heights.front().h.size()) + 1;
    yplus_note.clear();
    if (o.ogrid.yplus > 0.0)
        yplus_note = "first cell " + fmt(yplus_cell) + " m (" + fmt(yplus_cell / chord[static_cast<std::size_t>(src)]) +
                     " of the chord " + fmt(chord[static_cast<std::size_t>(src)]) + " m on " +
                     on_layer(src, spans[src]) + ") for y+ " + fmt(o.ogrid.yplus) + " at Re " + fmt(o.ogrid.reynolds) +
                     " (flat-plate Cf " + fmt(cf) + ")";
    if (o.ogrid.nj == 0)
        yplus_note += std::string(yplus_note.empty() ? "" : "; ") + "O-grid rows: " + std::to_string(nj) +
                      " nodes off the wall, for the heights to grow from the first cell to " +
                      fmt(heights.front().h.back()) + " m, half of " + fmt(o.ogrid.tuning.outer_size) +
                      " of the median wall spacing (" + fmt(median) + " m)";
    const OGridHeights& h = heights[static_cast<std::size_t>(src)];
    rep.ogrid_first_cell = h.h.front();
    rep.ogrid_thickness = h.thickness();
    rep.ogrid_outer_growth = h.outer_growth;
    heights_note.clear();
    if (h.capped) {
        const bool thick = h.thickness() > max_thickness * (1.0 - 1e-9);
        heights_note =
            "the O-grid's rows from " + std::to_string(h.outer_from + 1) + " on grow by " + fmt(h.outer_growth) +
            " instead of " + fmt(o.ogrid.growth) + ": " +
            (thick ? "its thickness, " + fmt(h.thickness()) + " m, is held to " + fmt(o.ogrid.tuning.width_factor) +
                         " of the narrowest passage (" + fmt(rep.passage_width) + " m on " + where + ")"
                   : "its outer cells, " + fmt(h.h.back()) + " m high, are held to " + fmt(o.ogrid.tuning.outer_size) +
                         " of the median wall spacing (" + fmt(median) + " m)");
    }
    return heights;
}

// Inlet and outlet: half the largest axial chord beyond the blade, within the endwalls.
void SourceBuilder::place_inlet_outlet() {
    z_in = le_axial - 0.5 * axial_chord;
    z_out = te_axial + 0.5 * axial_chord;
    if (b.kind == MachineKind::annular) {
        auto first_z = [](const std::vector<Vec2>& c) { return std::min(c.front().x(), c.back().x()); };
        auto last_z = [](const std::vector<Vec2>& c) { return std::max(c.front().x(), c.back().x()); };
        const double lo = std::max(first_z(b.hub), first_z(b.shroud));
        const double hi = std::min(last_z(b.hub), last_z(b.shroud));
        if (!o.inlet && z_in < lo) {
            z_in = lo;
            rep.notes.push_back("the inlet moves to z = " + fmt(lo) + " m, where both hub and shroud curves begin");
        }
        if (!o.outlet && z_out > hi) {
            z_out = hi;
            rep.notes.push_back("the outlet moves to z = " + fmt(hi) + " m, where the hub and shroud curves end");
        }
    }
    if (o.inlet) z_in = *o.inlet;
    if (o.outlet) z_out = *o.outlet;
    if (!(z_in < le_axial))
        throw InvalidOptionError(
            "SourceOptions::inlet",
            fmt(z_in) + " m must lie upstream of the blade's foremost point at " + fmt(le_axial) + " m");
    if (!(z_out > te_axial))
        throw InvalidOptionError(
            "SourceOptions::outlet",
            fmt(z_out) + " m must lie downstream of the blade's aftmost point at " + fmt(te_axial) + " m");
    rep.inlet = z_in;
    rep.outlet = z_out;
}

// Every layer's inlet and outlet lines and lower periodic rib, in parallel (a failure is
// reported for the lowest layer that fails, as in order).
void SourceBuilder::plan_ribs() {
    const double limit = o.tuning.periodic_angle_limit * pi / 180.0;
    detail::parallel_for(L, o.threads, [&](int k) {
        LayerPlan& p = plan[static_cast<std::size_t>(k)];
        const LayerSurface& surf = p.section.surface;
        p.m_in = surf.m_at_axial(z_in);
        p.m_out = surf.m_at_axial(z_out);
        // The O-grid must lie inside the passage, clear of both periodic ribs: the rib is
        // smoothed less (at last not at all) until it is.
        const std::vector<Vec2> layer_ring = ring_of(p.ogrid);
        auto fits = [&](const std::vector<Vec2>& lower) {
            std::vector<Vec2> upper = lower;
            for (Vec2& q : upper) q.y() += period;
            std::vector<Vec2> poly = lower;
            poly.insert(poly.end(), upper.rbegin(), upper.rend());
            bool inside = true;
            for (const Vec2& q : layer_ring) inside = inside && point_in_polygon(q, poly);
            return inside && !polyline_crosses(lower, layer_ring) && !polyline_crosses(upper, layer_ring);
        };
        bool ok = false;
        for (double s = o.tuning.rib_smoothing; !ok; s = s > 0.01 * o.tuning.rib_smoothing ? 0.5 * s : 0.0) {
            Rib rib = periodic_rib(p.section, p.m_in, p.m_out, period, limit, s, k);
            p.lower = std::move(rib.points);
            p.le = rib.le;
            p.te = rib.te;
            ok = fits(p.lower);
            if (s == 0.0) break;
        }
        if (!ok)
            throw MeshingError(on_layer(k, spans[k]) +
                               ": the O-grid does not fit in the blade passage (it reaches a "
                               "periodic boundary): reduce --first-cell, --growth or nj");
        p.lower_s = arc_lengths(p.lower);
        p.gap.resize(layer_ring.size());
        for (std::size_t i = 0; i < layer_ring.size(); ++i)
            p.gap[i] = periodic_polyline_distance(layer_ring[i], p.lower, period);
    });
}

// The mapping carries the source layer's triangles between the O-grid and the ribs to every
// layer: where a layer's gap is a small part of the source layer's, they arrive squeezed
// across it by that part, more than smoothing can mend. The smallest part goes to the report,
// and below a third a note says so.
void SourceBuilder::check_squeeze() {
    const auto& own = plan[static_cast<std::size_t>(src)].gap;
    for (int k = 0; k < L; ++k) {
        const auto& gap = plan[static_cast<std::size_t>(k)].gap;
        for (std::size_t i = 0; i < gap.size(); ++i) {
            if (!(own[i] > 0.0) || !(gap[i] / own[i] < rep.ogrid_squeeze)) continue;
            rep.ogrid_squeeze = gap[i] / own[i];
            rep.ogrid_squeeze_layer = k;
            rep.ogrid_squeeze_gap = gap[i];
            rep.ogrid_squeeze_node = static_cast<int>(i);
        }
    }
    if (rep.ogrid_squeeze < 1.0 / 3.0) {
        auto g3 = [](double v) {
            char buf[32];
            std::snprintf(buf, sizeof buf, "%.3g", v);
            return std::string(buf);
        };
        const int k = rep.ogrid_squeeze_layer;
        rep.notes.push_back("the O-grid comes within " + g3(rep.ogrid_squeeze_gap) +
                            " (in m', theta) of a periodic boundary at node " + std::to_string(rep.ogrid_squeeze_node) +
                            " of its outer ring on " + on_layer(k, spans[k]) + ", " + g3(rep.ogrid_squeeze) +
                            " of that node's room on the source layer: the triangles between arrive "
                            "squeezed and the mesh may be poor; fewer O-grid rings, a smaller --growth or --first-cell "
                            "leave more room");
    }
}

// The source layer's ring and its spacing, the ring nodes in m' order for the size function,
// and the inlet and outlet lines.
void SourceBuilder::prepare_size() {
    const LayerPlan& sp = source_plan();
    ring = ring_of(sp.ogrid);
    spacing = ring_spacing(ring);
    by_m.resize(static_cast<std::size_t>(ni));
    for (int i = 0; i < ni; ++i) by_m[static_cast<std::size_t>(i)] = i;
    std::stable_sort(by_m.begin(), by_m.end(), [&](int p, int q) {
        return ring[static_cast<std::size_t>(p)].x() < ring[static_cast<std::size_t>(q)].x();
    });
    s_min = *std::min_element(spacing.begin(), spacing.end());
    s_max = *std::max_element(spacing.begin(), spacing.end());
    size = [this](const Vec2& x) { return size_at(x); };
    size_periodic = [this](const Vec2& x) { return std::min(size(x), size(Vec2(x.x(), x.y() + period))); };
    inlet_line = {sp.lower.front(), sp.lower.front() + Vec2(0.0, period)};
    outlet_line = {sp.lower.back(), sp.lower.back() + Vec2(0.0, period)};
}

// The size: the O-grid ring's spacing, growing linearly away from it up to h_far.
// Graded up from the ring's spacing to h_far; where the ring is coarser than h_far (many
// source nodes), graded down from it instead: a triangle on a ring edge can never be smaller
// than that edge, and asking for it would keep the refinement going for ever.
// The ring nodes are visited outward in m' from x, and a direction ends where neither term
// can change any more: from there on s + d >= s_min + grading |dm'| cannot be below h, nor
// s - d <= s_max - grading |dm'| above the floor (with a margin for rounding, so the value is
// exactly the one over every node).
double SourceBuilder::size_at(const Vec2& x) const {
    double h = h_far, floor = 0.0;
    auto visit = [&](int i) {
        const double s = spacing[static_cast<std::size_t>(i)],
                     d = grading * (x - ring[static_cast<std::size_t>(i)]).norm();
        h = std::min(h, s + d);
        floor = std::max(floor, s - d);
    };
    auto settled = [&](int i) {
        const double reach = grading * std::abs(x.x() - ring[static_cast<std::size_t>(i)].x()) * (1.0 - 1e-12);
        return s_min + reach >= h && s_max - reach <= floor;
    };
    const auto mid = std::lower_bound(by_m.begin(), by_m.end(), x.x(),
                                      [&](int i, double v) { return ring[static_cast<std::size_t>(i)].x() < v; });
    for (auto up = mid; up != by_m.end() && !settled(*up); ++up) visit(*up);
    for (auto down = mid; down != by_m.begin() && !settled(*(down - 1)); --down) visit(*(down - 1));
    return std::max(h, floor);
}

// A point inside the blade marks the hole: a camber-line point whose inside is checked.
void SourceBuilder::find_hole_seed() {
    const LayerPlan& sp = source_plan();
    std::vector<Vec2> wall;
    for (int i = 0; i < ni; ++i) wall.push_back(sp.ogrid.at(i, 0));
    bool found = false;
    for (double u : {0.5, 0.4, 0.6, 0.3, 0.7, 0.2, 0.8}) {
        hole_seed = 0.5 * (sp.section.at(u) + sp.section.at(2.0 - u));
        if (point_in_polygon(hole_seed, wall)) {
            found = true;
            break;
        }
    }
    if (!found) throw MeshingError(on_layer(src, spans[src]) + ": no point found inside the blade section");
}

// The source mesh for the far-field size \p hf (into bnd, outer and mesh); its node count, the
// ring excluded.
int SourceBuilder::build(double hf) {
    h_far = hf;
    const LayerPlan& sp = source_plan();
    bnd.lower_f = graded_fractions(sp.lower, size_periodic, 2);
    bnd.inlet_f = graded_fractions(inlet_line, size, 2);
    bnd.outlet_f = graded_fractions(outlet_line, size, 2);
    outer_polygon();
    detail::PlanarDomain dom{outer, ring, hole_seed, {}, {}, {}};
    pair_ribs(dom);
    add_apexes(dom);
    const double sine = std::sin(o.tuning.min_angle * pi / 180.0);
    try {
        mesh = detail::triangulate(dom, size, sine * sine);
    } catch (const detail::RefinementStuck&) {
        // Above about 20.7 deg Ruppert's refinement need not end; at that bound it does.
        if (o.tuning.min_angle <= 20.7) throw;
        mesh = detail::triangulate(dom, size, 0.125);
        if (!relaxed)
            rep.notes.push_back("the source mesh's refinement did not end at --min-angle " + fmt(o.tuning.min_angle) +
                                " deg; refined with the 20.7 deg bound, which always ends");
        relaxed = true;
    }
    return static_cast<int>(mesh.points.size()) - ni;
}

// Outer polygon, counter-clockwise: lower rib, outlet, upper rib back, inlet down.
void SourceBuilder::outer_polygon() {
    const LayerPlan& sp = source_plan();
    outer.clear();
    outer.push_back(sp.lower.front());
    for (double f : bnd.lower_f) outer.push_back(at_fraction(sp.lower, sp.lower_s, f));
    outer.push_back(sp.lower.back());
    for (double f : bnd.outlet_f) outer.push_back(sp.lower.back() + Vec2(0.0, f * period));
    outer.push_back(sp.lower.back() + Vec2(0.0, period));
    for (auto it = bnd.lower_f.rbegin(); it != bnd.lower_f.rend(); ++it)
        outer.push_back(at_fraction(sp.lower, sp.lower_s, *it) + Vec2(0.0, period));
    outer.push_back(sp.lower.front() + Vec2(0.0, period));
    for (auto it = bnd.inlet_f.rbegin(); it != bnd.inlet_f.rend(); ++it)
        outer.push_back(sp.lower.front() + Vec2(0.0, *it * period));
}

// Lower segment s (lower node s to s + 1, node 0 the inlet corner) and upper segment
// c_out_up + np - s are each other's images.
void SourceBuilder::pair_ribs(detail::PlanarDomain& dom) const {
    const int npp = static_cast<int>(bnd.lower_f.size());
    const int cou = npp + 2 + static_cast<int>(bnd.outlet_f.size());
    dom.partner.assign(outer.size(), -1);
    dom.shift.assign(outer.size(), Vec2(0.0, 0.0));
    for (int s = 0; s <= npp; ++s) {
        dom.partner[static_cast<std::size_t>(s)] = cou + npp - s;
        dom.shift[static_cast<std::size_t>(s)] = Vec2(0.0, period);
        dom.partner[static_cast<std::size_t>(cou + npp - s)] = s;
        dom.shift[static_cast<std::size_t>(cou + npp - s)] = Vec2(0.0, -period);
    }
}

// A row of equilateral apexes inside the outer boundary: the triangles on the ribs
// start well shaped, so refinement never needs a point that would encroach a rib.
void SourceBuilder::add_apexes(detail::PlanarDomain& dom) const {
    const std::size_t no = outer.size();
    for (std::size_t i = 0; i < no; ++i) {
        const Vec2 a = outer[i], c = outer[(i + 1) % no];
        const Vec2 d = c - a;
        const double len = d.norm();
        const Vec2 apex = 0.5 * (a + c) + (std::sqrt(3.0) / 2.0) * Vec2(-d.y(), d.x());
        if (!point_in_polygon(apex, outer) || point_in_polygon(apex, ring)) continue;
        bool clear = true;
        for (std::size_t j = 0; j < no && clear; ++j)
            clear = point_segment_distance(apex, outer[j], outer[(j + 1) % no]) > 0.6 * len;
        for (std::size_t j = 0; j < ring.size() && clear; ++j) clear = (apex - ring[j]).norm() > len;
        for (const Vec2& q : dom.extra)
            if (clear) clear = (apex - q).norm() > 0.7 * len;
        if (clear) dom.extra.push_back(apex);
    }
}

// The far-field size whose mesh has about the requested node count; the mesh built with it.
void SourceBuilder::search_far_size() {
    const LayerPlan& sp = source_plan();
    const double area = std::abs(signed_area([&] {
                            std::vector<Vec2> poly = sp.lower;
                            for (auto it = sp.lower.rbegin(); it != sp.lower.rend(); ++it)
                                poly.push_back(*it + Vec2(0.0, period));
                            return poly;
                        }())) -
                        std::abs(signed_area(ring));
    const double target = o.source_nodes;
    const double h_max = period;  // no triangle larger than the pitch
    double h = std::min(h_max, std::sqrt(2.0 * area / (std::sqrt(3.0) * target)));
    // Secant steps on log(count) against log(h_far) until the target is bracketed, then
    // geometric bisection of the bracket (the count jumps where a rib gains a node, so the
    // secant alone can cycle); keep the closest count.
    double best_h = h;
    int best_n = -1;
    double h_prev = 0.0, n_prev = 0.0;
    double h_many = 0.0, h_few = 0.0;  // largest h with too many nodes, smallest with too few
    for (int it = 0; it < 16; ++it) {
        const int n = build(h);
        if (best_n < 0 || std::abs(n - target) < std::abs(best_n - target)) {
            best_n = n;
            best_h = h;
        }
        if (std::abs(n - target) <= std::max(2.0, 0.01 * target)) break;
        if (n > target)
            h_many = std::max(h_many, h);
        else
            h_few = h_few == 0.0 ? h : std::min(h_few, h);
        double next;
        if (h_many > 0.0 && h_few > 0.0) {
            if (h_few / h_many < 1.0 + 1e-6) break;
            next = std::sqrt(h_many * h_few);
        } else {
            double slope = -2.0;  // count ~ h^-2 for a uniform mesh
            if (it > 0 && std::abs(std::log(h) - std::log(h_prev)) > 1e-9) {
                slope = (std::log(static_cast<double>(n)) - std::log(n_prev)) / (std::log(h) - std::log(h_prev));
                if (!(slope < -0.1)) slope = -0.1;
            }
            next = h * std::exp((std::log(target) - std::log(static_cast<double>(n))) / slope);
            next = std::clamp(next, 0.25 * h, 4.0 * h);
        }
        h_prev = h;
        n_prev = n;
        if (next > h_max) next = h_max;
        if (next == h) break;
        h = next;
    }
    if (best_h != h_far) build(best_h);
    if (std::abs(best_n - target) > std::max(2.0, 0.05 * target))
        rep.notes.push_back("the source mesh has " + std::to_string(best_n) + " nodes for the " +
                            std::to_string(o.source_nodes) +
                            " requested: the O-grid ring's spacing and the grading fix the rest");
}

// The stack: ring, periodic ribs, inlet, outlet, corners, interior.
LayerStack SourceBuilder::make_stack() {
    LayerStack stack(b, spans, ni, nj);
    stack.source_layer = src;
    stack.blade_file = b.source;
    stack.settings = settings();
    for (int k = 0; k < L; ++k) stack.layer(k).ogrid = plan[static_cast<std::size_t>(k)].ogrid;
    const OuterLayout layout(static_cast<int>(outer.size()), ni, bnd);
    const Sides sides = classify(layout);
    std::vector<int> vmap(mesh.points.size(), -1);
    // Room for every vertex, edge and face at once: a vertex carries one coordinate array per
    // layer, and growing them vertex by vertex would move them again and again.
    stack.mesh().reserve(mesh.points.size(), mesh.points.size() + mesh.triangles.size(), mesh.triangles.size());
    std::vector<Vec2> per(static_cast<std::size_t>(L));
    for (int i = 0; i < ni; ++i) {
        for (int k = 0; k < L; ++k)
            per[static_cast<std::size_t>(k)] = plan[static_cast<std::size_t>(k)].ogrid.at(i, nj - 1);
        vmap[static_cast<std::size_t>(layout.n_outer + i)] = stack.add_vertex(VertexRole::interface, per).idx();
    }
    add_ribs(stack, vmap, sides);
    add_inlet_outlet(stack, vmap, sides);
    add_corners(stack, vmap, layout);
    const std::optional<HilbertKey> key = add_interior(stack, vmap, layout);
    for (std::size_t i = 0; i < vmap.size(); ++i)
        if (vmap[i] < 0) throw MeshingError("internal: an unmapped source-mesh vertex");
    add_faces(stack, vmap, key);
    for (int k = 0; k < L; ++k) stack.layer(k).interior_set = k == src;
    return stack;
}

std::string SourceBuilder::settings() const {
    std::ostringstream os;
    os << "layers=" << L << " cluster=" << o.cluster << " ogrid=" << ni << "x" << nj
       << " first-cell=" << o.ogrid.first_cell << (o.ogrid.first_cell_absolute ? "m" : "")
       << " growth=" << o.ogrid.growth;
    if (o.ogrid.yplus > 0.0) os << " yplus=" << o.ogrid.yplus << " reynolds=" << o.ogrid.reynolds;
    os << " source-nodes=" << o.source_nodes << " source-span=" << o.tuning.source_span << " inlet=" << z_in
       << " outlet=" << z_out << " periodic-angle-limit=" << o.tuning.periodic_angle_limit
       << " rib-smoothing=" << o.tuning.rib_smoothing << " grading=" << o.tuning.grading
       << " min-angle=" << o.tuning.min_angle;
    return os.str();
}

// The planar mesh's boundary nodes by side, in order along each; the ribs' nodes must pair.
Sides SourceBuilder::classify(const OuterLayout& layout) const {
    const LayerPlan& sp = source_plan();
    Sides sides;
    for (int i = 0; i < static_cast<int>(mesh.points.size()); ++i) {
        const Vec2& p = mesh.points[static_cast<std::size_t>(i)];
        switch (layout.kind_of(i, mesh.segment)) {
            case OuterLayout::k_lower:
                sides.lower.push_back({fraction_on(sp.lower, sp.lower_s, p), i});
                break;
            case OuterLayout::k_upper:
                sides.upper.push_back({fraction_on(sp.lower, sp.lower_s, p - Vec2(0.0, period)), i});
                break;
            case OuterLayout::k_inlet:
                sides.inlet.push_back({(p.y() - sp.lower.front().y()) / period, i});
                break;
            case OuterLayout::k_outlet:
                sides.outlet.push_back({(p.y() - sp.lower.back().y()) / period, i});
                break;
            default:
                break;
        }
    }
    for (auto* v : {&sides.lower, &sides.upper, &sides.inlet, &sides.outlet}) std::sort(v->begin(), v->end());
    if (sides.lower.size() != sides.upper.size())
        throw MeshingError(on_layer(src, spans[src]) + ": the periodic ribs have " +
                           std::to_string(sides.lower.size()) + " and " + std::to_string(sides.upper.size()) +
                           " nodes");
    for (std::size_t r = 0; r < sides.lower.size(); ++r)
        if (std::abs(sides.lower[r].first - sides.upper[r].first) > 1e-9)
            throw MeshingError(on_layer(src, spans[src]) + ": unpaired periodic nodes");
    return sides;
}

// Rib nodes keep their place relative to the blade: a node's arc-length fraction on the
// source layer's inlet extension, camber part or outlet extension is kept on the same piece
// of every other layer (a single fraction of the whole rib would slide the nodes along the
// rib against the blade as the stagger and the extensions change with span).
void SourceBuilder::add_ribs(LayerStack& stack, std::vector<int>& vmap, const Sides& sides) const {
    // Plain variables, not a structured binding: lambdas capture those only since C++20, which
    // clang 14 (the sanitizer and fuzzing build) does not implement.
    const std::pair<double, double> src_ends = piece_ends(source_plan());
    const double src_le = src_ends.first, src_te = src_ends.second;
    auto rib_point = [&](int k, double f) {
        const LayerPlan& p = plan[static_cast<std::size_t>(k)];
        const auto [le, te] = piece_ends(p);
        double g;
        if (f <= src_le)
            g = f / src_le * le;
        else if (f <= src_te)
            g = le + (f - src_le) / (src_te - src_le) * (te - le);
        else
            g = te + (f - src_te) / (1.0 - src_te) * (1.0 - te);
        return at_fraction(p.lower, p.lower_s, g);
    };
    std::vector<Vec2> per(static_cast<std::size_t>(L));
    for (std::size_t r = 0; r < sides.lower.size(); ++r) {
        const double f = sides.lower[r].first;
        for (int k = 0; k < L; ++k) per[static_cast<std::size_t>(k)] = rib_point(k, f);
        per[static_cast<std::size_t>(src)] = mesh.points[static_cast<std::size_t>(sides.lower[r].second)];
        const int lo = stack.add_vertex(VertexRole::periodic_lower, per).idx();
        for (int k = 0; k < L; ++k) per[static_cast<std::size_t>(k)].y() += period;
        const int up = stack.add_vertex(VertexRole::periodic_upper, per).idx();
        stack.set_partner(OpenMesh::VertexHandle(lo), up);
        stack.set_partner(OpenMesh::VertexHandle(up), lo);
        vmap[static_cast<std::size_t>(sides.lower[r].second)] = lo;
        vmap[static_cast<std::size_t>(sides.upper[r].second)] = up;
    }
}

void SourceBuilder::add_inlet_outlet(LayerStack& stack, std::vector<int>& vmap, const Sides& sides) const {
    std::vector<Vec2> per(static_cast<std::size_t>(L));
    for (const auto& [list, role, at_inlet] :
         {std::tuple{&sides.inlet, VertexRole::inlet, true}, std::tuple{&sides.outlet, VertexRole::outlet, false}}) {
        for (const auto& [g, i] : *list) {
            for (int k = 0; k < L; ++k) {
                const LayerPlan& p = plan[static_cast<std::size_t>(k)];
                per[static_cast<std::size_t>(k)] =
                    (at_inlet ? p.lower.front() : p.lower.back()) + Vec2(0.0, g * period);
            }
            per[static_cast<std::size_t>(src)] = mesh.points[static_cast<std::size_t>(i)];
            vmap[static_cast<std::size_t>(i)] = stack.add_vertex(role, per).idx();
        }
    }
}

void SourceBuilder::add_corners(LayerStack& stack, std::vector<int>& vmap, const OuterLayout& layout) const {
    std::vector<Vec2> per(static_cast<std::size_t>(L));
    for (const int corner : {layout.c_in_lo, layout.c_in_up, layout.c_out_lo, layout.c_out_up}) {
        const bool up = corner == layout.c_in_up || corner == layout.c_out_up;
        const bool in = corner == layout.c_in_lo || corner == layout.c_in_up;
        for (int k = 0; k < L; ++k) {
            const LayerPlan& p = plan[static_cast<std::size_t>(k)];
            per[static_cast<std::size_t>(k)] = (in ? p.lower.front() : p.lower.back()) + Vec2(0.0, up ? period : 0.0);
        }
        vmap[static_cast<std::size_t>(corner)] = stack.add_vertex(VertexRole::corner, per).idx();
    }
    for (auto [a, c] : {std::pair{layout.c_in_lo, layout.c_in_up}, std::pair{layout.c_out_lo, layout.c_out_up}}) {
        stack.set_partner(OpenMesh::VertexHandle(vmap[static_cast<std::size_t>(a)]), vmap[static_cast<std::size_t>(c)]);
        stack.set_partner(OpenMesh::VertexHandle(vmap[static_cast<std::size_t>(c)]), vmap[static_cast<std::size_t>(a)]);
    }
}

// On large layers, interior nodes and triangles in the order of a Hilbert curve through the
// source layer: neighbours in the mesh are then mostly near in memory too, so every later
// stage (node-by-node smoothing, relaxation, swapping, extrusion) reads a node's ring from
// cache; the triangulator's own order follows its refinement and scatters them. Small
// layers fit the caches whatever the order and keep the triangulator's: the order of the
// node-by-node sweeps changes the result, and at the paper's resolution the triangulator's
// order gives the better mesh, in less time. Returns the curve's key if the order is the
// curve's (the triangles then follow it too).
std::optional<HilbertKey> SourceBuilder::add_interior(LayerStack& stack, std::vector<int>& vmap,
                                                      const OuterLayout& layout) const {
    std::vector<std::pair<std::uint64_t, int>> interior;  // (its key on the curve, or 0; its index)
    for (int i = 0; i < static_cast<int>(mesh.points.size()); ++i)
        if (layout.kind_of(i, mesh.segment) == OuterLayout::k_interior) interior.emplace_back(0, i);
    std::optional<HilbertKey> key;
    if (interior.size() > hilbert_order_above) {
        key.emplace(mesh.points);
        for (auto& [at, i] : interior) at = (*key)(mesh.points[static_cast<std::size_t>(i)]);
        std::sort(interior.begin(), interior.end());
    }
    std::vector<Vec2> per(static_cast<std::size_t>(L));
    for (const auto& [unused, i] : interior) {
        for (int k = 0; k < L; ++k) per[static_cast<std::size_t>(k)] = Vec2(nan, nan);
        per[static_cast<std::size_t>(src)] = mesh.points[static_cast<std::size_t>(i)];
        vmap[static_cast<std::size_t>(i)] = stack.add_vertex(VertexRole::interior, per).idx();
    }
    return key;
}

void SourceBuilder::add_faces(LayerStack& stack, const std::vector<int>& vmap,
                              const std::optional<HilbertKey>& key) const {
    TriMesh& tm = stack.mesh();
    std::vector<std::pair<std::uint64_t, int>> faces;  // as the interior nodes, by centroid
    faces.reserve(mesh.triangles.size());
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f) faces.emplace_back(0, static_cast<int>(f));
    if (key) {
        for (auto& [at, f] : faces) {
            const auto& t = mesh.triangles[static_cast<std::size_t>(f)];
            at = (*key)((mesh.points[static_cast<std::size_t>(t[0])] + mesh.points[static_cast<std::size_t>(t[1])] +
                         mesh.points[static_cast<std::size_t>(t[2])]) /
                        3.0);
        }
        std::sort(faces.begin(), faces.end());
    }
    for (const auto& [unused, index] : faces) {
        const auto& t = mesh.triangles[static_cast<std::size_t>(index)];
        const auto f = tm.add_face(OpenMesh::VertexHandle(vmap[static_cast<std::size_t>(t[0])]),
                                   OpenMesh::VertexHandle(vmap[static_cast<std::size_t>(t[1])]),
                                   OpenMesh::VertexHandle(vmap[static_cast<std::size_t>(t[2])]));
        if (!f.is_valid()) throw MeshingError("the source mesh is not manifold");
    }
}

// Verify and report the source mesh.
void SourceBuilder::report_source_mesh() {
    rep.source_nodes = static_cast<int>(mesh.points.size()) - ni;
    rep.triangles = static_cast<int>(mesh.triangles.size());
    rep.min_angle = 180.0;
    rep.max_angle = 0.0;
    rep.min_tau = 1.0;
    for (const auto& t : mesh.triangles) {
        const Vec2 &a = mesh.points[static_cast<std::size_t>(t[0])], &bb = mesh.points[static_cast<std::size_t>(t[1])],
                   &c = mesh.points[static_cast<std::size_t>(t[2])];
        const double q = tau(a, bb, c);
        rep.min_tau = std::min(rep.min_tau, q);
        for (double ang : angles_deg(a, bb, c)) {
            rep.min_angle = std::min(rep.min_angle, ang);
            rep.max_angle = std::max(rep.max_angle, ang);
        }
        if (!(q > 0.0))
            throw MeshingError(on_layer(src, spans[src]) +
                               ": the source mesh has an inverted "
                               "triangle near (" +
                               fmt(a.x()) + ", " + fmt(a.y()) + ")");
    }
}

}  // namespace

LayerStack build_source(const BladeSurface& blade, const SourceOptions& o, SourceReport* report) {
    SourceReport local;
    SourceReport& rep = report ? *report : local;
    rep = SourceReport{};
    check_source_options(o);
    return SourceBuilder(blade, o, rep).run();
}

}  // namespace turbo
