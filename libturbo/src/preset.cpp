#include "turbo/preset.h"

#include "turbo/blade_surface.h"
#include "turbo/error.h"
#include "turbo/layer_surface.h"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <sstream>

namespace turbo {

namespace {

constexpr double pi = 3.14159265358979323846;
constexpr double deg = pi / 180.0;

// A circular-arc camber line parametrised by arc length l in [0, length], from the leading
// edge at the origin to the trailing edge at (chord, 0); it bulges toward +y for positive
// camber.
struct Camber {
    double chord, camber, radius = 0.0, length;
    Vec2 centre{0.0, 0.0};
    Camber(double c, double theta) : chord(c), camber(theta), length(c) {
        if (std::abs(theta) > 1e-9) {
            radius = c / (2.0 * std::sin(theta / 2.0));
            centre = {c / 2.0, -radius * std::cos(theta / 2.0)};
            length = radius * theta;
        }
    }
    double angle(double l) const { return radius == 0.0 ? 0.0 : -camber / 2.0 + l / radius; }
    Vec2 point(double l) const {
        if (radius == 0.0) return {l, 0.0};
        const double a = angle(l);
        return centre + radius * Vec2(std::sin(a), std::cos(a));
    }
    Vec2 tangent(double l) const {
        const double a = angle(l);
        return {std::cos(a), -std::sin(a)};
    }
    Vec2 normal(double l) const {
        const Vec2 t = tangent(l);
        return {-t.y(), t.x()};
    }
};

// Half-thickness between the edge circles, u in [0, 1]: linear from r_le to r_te plus a bump
// u (1 - u)^2 whose amplitude gives the requested maximum.
struct Thickness {
    double rle, rte, amp = 0.0;
    double operator()(double u) const { return rle * (1 - u) + rte * u + amp * u * (1 - u) * (1 - u); }
    double slope(double u) const { return rte - rle + amp * (1 - u) * (1 - 3 * u); }
    double max() const {
        // The maximum sits where the slope vanishes; the slope is quadratic in u.
        double best = std::max((*this)(0.0), (*this)(1.0));
        const double a = 3 * amp, b = -4 * amp, c = amp + rte - rle;
        const double disc = b * b - 4 * a * c;
        if (amp > 0 && disc >= 0)
            for (double sgn : {-1.0, 1.0}) {
                const double u = (-b + sgn * std::sqrt(disc)) / (2 * a);
                if (u > 0 && u < 1) best = std::max(best, (*this)(u));
            }
        return best;
    }
};

std::string describe(const SectionDesign& d) {
    std::ostringstream os;
    os << "stagger " << d.stagger_deg << " deg, camber " << d.camber_deg << " deg, chord " << d.chord
       << " m, thickness " << d.thickness << ", edge radii " << d.le_radius << "/" << d.te_radius;
    return os.str();
}

// The closed counter-clockwise section outline in the developed blade-to-blade plane
// (x axial, y tangential), centroid at the origin.
std::vector<Vec2> make_profile(const SectionDesign& d, int per_side) {
    const double c = d.chord;
    if (!(c > 0) || !(d.thickness > 0) || !(d.le_radius > 0) || !(d.te_radius > 0) || !(std::abs(d.camber_deg) < 170) ||
        per_side < 8)
        throw InvalidInputError("invalid section design: " + describe(d));
    const double theta = std::abs(d.camber_deg) * deg;
    const Camber cam(c, theta);
    Thickness h{d.le_radius * c, d.te_radius * c};
    const double la = h.rle, lb = cam.length - h.rte, run = lb - la;
    const double target = d.thickness * c / 2.0;
    if (!(run > 0) || target <= std::max(h.rle, h.rte))
        throw InvalidInputError(
            "invalid section design (edge circles larger than the "
            "thickness allows): " +
            describe(d));
    double lo = 0.0, hi = 10.0 * target;  // the bump peaks at 4/27: amp <= 6.75 target
    for (int it = 0; it < 200; ++it) {
        h.amp = 0.5 * (lo + hi);
        (h.max() < target ? lo : hi) = h.amp;
    }
    h.amp = 0.5 * (lo + hi);

    // Envelope of the circles of radius h centred on the camber line: each side point is
    // P + h (-h' T +- sqrt(1 - h'^2) N), with h' = dh/dl.
    std::vector<Vec2> lower, upper;
    std::vector<Vec2> dir_lo, dir_up;
    for (int i = 0; i < per_side; ++i) {
        const double u = 0.5 * (1.0 - std::cos(pi * i / (per_side - 1)));
        const double l = la + u * run;
        const double hh = h(u), hp = h.slope(u) / run;
        if (std::abs(hp) >= 0.95 || (cam.radius != 0 && hh >= 0.9 * std::abs(cam.radius)))
            throw InvalidInputError("invalid section design (the sides fold): " + describe(d));
        const double q = std::sqrt(1.0 - hp * hp);
        const Vec2 T = cam.tangent(l), N = cam.normal(l), P = cam.point(l);
        dir_lo.push_back(-hp * T - q * N);
        dir_up.push_back(-hp * T + q * N);
        lower.push_back(P + hh * dir_lo.back());
        upper.push_back(P + hh * dir_up.back());
    }
    // Edge arcs swept counter-clockwise from `from` to `to` around centre c, radius r,
    // interior points only.
    auto arc = [](std::vector<Vec2>& out, const Vec2& c, double r, const Vec2& from, const Vec2& to, int count) {
        const double a0 = std::atan2(from.y(), from.x());
        double sweep = std::atan2(to.y(), to.x()) - a0;
        while (sweep <= 0) sweep += 2 * pi;
        for (int i = 1; i < count; ++i) {
            const double a = a0 + sweep * i / count;
            out.push_back(c + r * Vec2(std::cos(a), std::sin(a)));
        }
    };
    std::vector<Vec2> loop;
    arc(loop, cam.point(la), h.rle, dir_up.front(), dir_lo.front(), 24);
    loop.insert(loop.end(), lower.begin(), lower.end());
    arc(loop, cam.point(lb), h.rte, dir_lo.back(), dir_up.back(), 16);
    loop.insert(loop.end(), upper.rbegin(), upper.rend());
    if (d.camber_deg < 0)  // reverse camber: mirror, keeping the loop counter-clockwise
        for (Vec2& p : loop) p.y() = -p.y();
    if (d.camber_deg < 0) std::reverse(loop.begin(), loop.end());

    // Exact chord and stagger for the leading edge to trailing edge line (farthest points).
    auto [a, b] = farthest_pair(loop);
    if (loop[b].x() < loop[a].x()) std::swap(a, b);
    const Vec2 ab = loop[b] - loop[a];
    const double scale = c / ab.norm();
    const Eigen::Rotation2Dd turn(d.stagger_deg * deg - std::atan2(ab.y(), ab.x()));
    const Vec2 origin = loop[a];
    for (Vec2& p : loop) p = turn * ((p - origin) * scale);
    const Vec2 centroid = polygon_centroid(loop);
    for (Vec2& p : loop) p -= centroid;
    return loop;
}

double blend(double hub, double tip, double s) {
    const double w = s * s * (3.0 - 2.0 * s);
    return hub + (tip - hub) * w;
}

}  // namespace

SectionDesign design_at(const BladeDesign& d, double s) {
    const SectionDesign &a = d.at_hub, &b = d.at_tip;
    return {blend(a.stagger_deg, b.stagger_deg, s),
            blend(a.camber_deg, b.camber_deg, s),
            blend(a.chord, b.chord, s),
            blend(a.thickness, b.thickness, s),
            blend(a.le_radius, b.le_radius, s),
            blend(a.te_radius, b.te_radius, s)};
}

Blade generate_blade(const BladeDesign& d) {
    if (d.sections < 2) throw InvalidInputError("a blade design needs at least 2 sections");
    Blade b;
    b.name = d.name;
    b.kind = d.kind;
    if (d.kind == MachineKind::annular) {
        b.blade_count = d.blade_count;
        b.hub = d.hub;
        b.shroud = d.shroud;
    } else {
        b.pitch = d.pitch;
        b.span_hub = d.span_hub;
        b.span_shroud = d.span_shroud;
    }
    b.units = "m";
    b.source = "preset " + d.name;
    const MeridionalMap map(b);
    for (int k = 0; k < d.sections; ++k) {
        const double s = static_cast<double>(k) / (d.sections - 1);
        const std::vector<Vec2> loop = make_profile(design_at(d, s), d.points_per_side);
        BladeSection sec;
        std::ostringstream label;
        label << "at " << 100.0 * s << " % span";
        sec.label = label.str();
        const LayerSurface layer(map, s);
        // Conformal placement: the developed plane at the stacking point's radius.
        const double mc = layer.m_at_axial(0.0), rc = layer.scale(mc);
        for (const Vec2& p : loop) sec.points.push_back(layer.to_3d({mc + p.x() / rc, p.y() / rc}));
        b.sections.push_back(std::move(sec));
    }
    (void)BladeSurface(b);  // validates
    return b;
}

std::vector<std::string> preset_names() { return {"rotor88", "flared", "cascade"}; }

BladeDesign preset(const std::string& name) {
    BladeDesign d;
    d.name = name;
    if (name == "rotor88") {
        // The paper's challenge: a last-stage-turbine-like rotor twisted by 88 degrees.
        d.blade_count = 50;
        d.hub = {{-0.3, 1.0}, {0.3, 1.0}};
        d.shroud = {{-0.3, 2.0}, {0.3, 2.0}};
        d.at_hub = {20.0, 110.0, 0.16, 0.20, 0.03, 0.010};
        d.at_tip = {-68.0, 12.0, 0.22, 0.05, 0.008, 0.004};
    } else if (name == "flared") {
        // 40 degrees of twist between a conical hub and a flared shroud.
        d.blade_count = 50;
        const double z0 = -0.25, z1 = 0.25;
        d.hub = {{z0, 1.0}, {z1, 1.1}};
        for (int i = 0; i <= 40; ++i) {
            const double q = i / 40.0;
            d.shroud.push_back({z0 + q * (z1 - z0), 1.8 + 0.3 * q * q});
        }
        d.at_hub = {10.0, 90.0, 0.17, 0.18, 0.025, 0.010};
        d.at_tip = {-30.0, 40.0, 0.20, 0.08, 0.012, 0.006};
    } else if (name == "cascade") {
        // The simplest case: a linear cascade of one untwisted section.
        d.kind = MachineKind::cascade;
        d.pitch = 0.1;
        d.span_hub = 0.0;
        d.span_shroud = 0.1;
        d.sections = 2;
        d.at_hub = d.at_tip = {20.0, 40.0, 0.12, 0.10, 0.02, 0.008};
    } else {
        std::string names;
        for (const std::string& n : preset_names()) names += (names.empty() ? "" : ", ") + n;
        throw InvalidInputError("unknown preset '" + name + "' (known: " + names + ")");
    }
    return d;
}

namespace {

// splitmix64 (Steele, Lea, Flood 2014): portable, unlike the standard distributions.
class Random {
public:
    explicit Random(std::uint64_t seed) : state_(seed) {}
    std::uint64_t next() {
        std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
        return z ^ (z >> 31);
    }
    double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53; }
    int integer(int lo, int hi) { return lo + static_cast<int>(next() % static_cast<std::uint64_t>(hi - lo + 1)); }

private:
    std::uint64_t state_;
};

}  // namespace

RandomBlade random_blade(std::uint64_t seed) {
    Random rng(seed);
    RandomBlade r;
    for (int draw = 0; draw < 1000; ++draw) {
        BladeDesign d;
        d.name = "random" + std::to_string(seed);
        const bool annular = rng.uniform(0.0, 1.0) < 0.85;
        d.kind = annular ? MachineKind::annular : MachineKind::cascade;
        d.blade_count = rng.integer(12, 80);
        const double ratio = rng.uniform(0.4, 0.9), r_tip = 1.0, r_hub = ratio * r_tip;
        // Endwall slopes as fractions of the annulus height, so the passage stays open.
        const double hub_slope = rng.uniform(-0.2, 0.2), shroud_slope = rng.uniform(-0.1, 0.1);
        d.pitch = 0.1;
        const double cascade_span = rng.uniform(0.5, 3.0) * d.pitch;
        const double pitch_hub = annular ? 2.0 * pi * r_hub / d.blade_count : d.pitch;
        const double pitch_tip = annular ? 2.0 * pi * r_tip / d.blade_count : d.pitch;
        const double variation = rng.uniform(0.0, 100.0) * (rng.uniform(0.0, 1.0) < 0.5 ? -1.0 : 1.0);
        const double mean = rng.uniform(-25.0, 25.0);
        SectionDesign* ends[2] = {&d.at_hub, &d.at_tip};
        const double pitches[2] = {pitch_hub, pitch_tip};
        bool ok = true;
        for (int e = 0; e < 2; ++e) {
            SectionDesign& s = *ends[e];
            s.stagger_deg = mean + (e == 0 ? 0.5 : -0.5) * variation;
            s.camber_deg = rng.uniform(0.0, 120.0);
            s.chord = rng.uniform(0.6, 2.0) * pitches[e];
            s.thickness = rng.uniform(0.02, 0.25);
            s.le_radius = s.thickness * rng.uniform(0.10, 0.20);
            s.te_radius = s.thickness * rng.uniform(0.05, 0.10);
            if (std::abs(s.stagger_deg) + s.camber_deg / 2.0 > 75.0) ok = false;
            if (pitches[e] * std::cos(s.stagger_deg * deg) < 2.0 * s.thickness * s.chord) ok = false;
        }
        r.layers = rng.integer(2, 101);
        if (!ok) {
            ++r.redraws;
            continue;
        }
        // The domain: the inlet and outlet sit half the largest axial chord beyond the blade.
        const double half = 1.5 * std::max(d.at_hub.chord, d.at_tip.chord);
        if (annular) {
            const double height = r_tip - r_hub;
            d.hub = {{-half, r_hub - hub_slope * height}, {half, r_hub + hub_slope * height}};
            d.shroud = {{-half, r_tip - shroud_slope * height}, {half, r_tip + shroud_slope * height}};
        } else {
            d.span_hub = 0.0;
            d.span_shroud = cascade_span;
        }
        char line[400];
        const SectionDesign &h = d.at_hub, &t = d.at_tip;
        if (annular)
            std::snprintf(line, sizeof line, "annular, %d blades, hub/tip %.3f", d.blade_count, ratio);
        else
            std::snprintf(line, sizeof line, "cascade, span %.3f pitches", cascade_span / d.pitch);
        std::string text = line;
        std::snprintf(line, sizeof line,
                      ", hub/tip: stagger %.1f/%.1f deg, camber %.1f/%.1f deg, solidity %.2f/%.2f, thickness %.1f/%.1f "
                      "%%, %d layers",
                      h.stagger_deg, t.stagger_deg, h.camber_deg, t.camber_deg, h.chord / pitch_hub,
                      t.chord / pitch_tip, 100.0 * h.thickness, 100.0 * t.thickness, r.layers);
        r.summary = text + line;
        r.design = std::move(d);
        return r;
    }
    throw InvalidInputError("random blade " + std::to_string(seed) + ": 1000 draws gave no blade row");
}

}  // namespace turbo
