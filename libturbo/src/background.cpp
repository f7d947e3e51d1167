#include "turbo/background.h"

#include "outer_loop.h"

#include "turbo/error.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace turbo {

Vec2 bilinear(const std::array<Vec2, 4>& c, double u, double v) {
    return (1.0 - u) * (1.0 - v) * c[0] + u * (1.0 - v) * c[1] + u * v * c[2] + (1.0 - u) * v * c[3];
}

std::optional<Vec2> invert_bilinear(const std::array<Vec2, 4>& c, const Vec2& x) {
    // x = p00 + u e1 + v e2 + u v e3; eliminating v gives a u^2 + b u + cc = 0.
    const Vec2 e1 = c[1] - c[0], e2 = c[3] - c[0], e3 = c[0] - c[1] + c[2] - c[3];
    const Vec2 h = x - c[0];
    const double scale = std::max({e1.squaredNorm(), e2.squaredNorm(), 1e-300});
    const double a = cross(e3, e1), b = cross(e2, e1) + cross(h, e3), cc = cross(h, e2);
    double roots[2];
    int n = 0;
    if (std::abs(a) <= 1e-12 * scale) {
        if (b == 0.0) return std::nullopt;
        roots[n++] = -cc / b;
    } else {
        const double disc = b * b - 4.0 * a * cc;
        if (disc < 0.0) return std::nullopt;
        const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
        if (q != 0.0) roots[n++] = cc / q;
        roots[n++] = q / a;
    }
    std::optional<Vec2> best;
    double best_out = std::numeric_limits<double>::infinity();
    for (int r = 0; r < n; ++r) {
        const double u = roots[r];
        const Vec2 d = e2 + u * e3;
        const double dd = d.squaredNorm();
        if (!(dd > 0.0)) continue;
        const double v = (h - u * e1).dot(d) / dd;
        const double out = std::max({0.0, -u, u - 1.0, -v, v - 1.0});
        if (out < best_out) {
            best_out = out;
            best = Vec2(u, v);
        }
    }
    if (!best) return std::nullopt;
    // Two Newton steps remove the rounding of the closed form.
    Vec2 uv = *best;
    for (int it = 0; it < 2; ++it) {
        const Vec2 f = bilinear(c, uv.x(), uv.y()) - x;
        const Vec2 ju = e1 + uv.y() * e3, jv = e2 + uv.x() * e3;
        const double det = cross(ju, jv);
        if (!(std::abs(det) > 1e-300)) break;
        uv -= Vec2(cross(f, jv) / det, cross(ju, f) / det);
    }
    if (!std::isfinite(uv.x()) || !std::isfinite(uv.y())) return std::nullopt;
    return uv;
}

namespace {

std::string layer_name(int k) { return "layer " + std::to_string(k); }

// The stack's boundary as seen by the block construction, with positions on every layer.
struct Frame {
    int ni = 0, L = 0;
    std::vector<int> loop;        // outer boundary vertices, counter-clockwise, loop[0] = inlet lower corner
    int c2 = 0, c3 = 0, c4 = 0;   // loop positions of the other corners (outlet lower, outlet upper, inlet upper)
    int in_mid = 0, out_mid = 0;  // loop positions of the inlet and outlet middle nodes
    std::vector<std::vector<Vec2>> ring, outer;  // per layer
};

Frame make_frame(const LayerStack& st) {
    Frame f;
    const TriMesh& m = st.mesh();
    f.ni = st.ni();
    f.L = st.layer_count();
    if (m.n_faces() == 0) throw InvalidInputError("the stack has no source triangulation");
    for (int i = 0; i < f.ni; ++i)
        if (i >= static_cast<int>(m.n_vertices()) || st.role(OpenMesh::VertexHandle(i)) != VertexRole::interface)
            throw InvalidInputError("vertex " + std::to_string(i) +
                                    " should lie on the O-grid ring (the stack's first ni vertices)");
    // The outer boundary loop, counter-clockwise from a corner.
    std::vector<int> loop = detail::outer_boundary_loop(st);
    const int R = st.source_layer;
    auto P = [&](int k, int v) { return st.point(k, OpenMesh::VertexHandle(v)); };
    // Rotate to the inlet lower corner: the corner with the smallest m', then theta.
    std::size_t first = loop.size();
    for (std::size_t i = 0; i < loop.size(); ++i) {
        if (st.role(OpenMesh::VertexHandle(loop[i])) != VertexRole::corner) continue;
        if (first == loop.size()) {
            first = i;
            continue;
        }
        const Vec2 a = P(R, loop[i]), b = P(R, loop[first]);
        if (a.x() < b.x() - 1e-12 * std::abs(b.x()) - 1e-300 ||
            (std::abs(a.x() - b.x()) <= 1e-12 * std::abs(b.x()) + 1e-300 && a.y() < b.y()))
            first = i;
    }
    std::rotate(loop.begin(), loop.begin() + static_cast<std::ptrdiff_t>(first), loop.end());
    // The roles in loop order must read: corner, lower rib, corner, outlet, corner, upper rib,
    // corner, inlet.
    const VertexRole expect[4] = {VertexRole::periodic_lower, VertexRole::outlet, VertexRole::periodic_upper,
                                  VertexRole::inlet};
    const char* names[4] = {"lower periodic rib", "outlet", "upper periodic rib", "inlet"};
    int corner_pos[4] = {0, 0, 0, 0};
    int side = 0;
    std::vector<int> count(4, 0);
    for (std::size_t i = 1; i <= loop.size(); ++i) {
        const VertexRole r = i == loop.size() ? VertexRole::corner : st.role(OpenMesh::VertexHandle(loop[i]));
        if (r == VertexRole::corner) {
            if (count[static_cast<std::size_t>(side)] == 0)
                throw InvalidInputError(std::string("the stack's ") + names[side] +
                                        " has no nodes between its corners");
            ++side;
            if (side > 4 || (side == 4 && i != loop.size()))
                throw InvalidInputError("the stack's outer boundary has more than four corners");
            if (side < 4) corner_pos[side] = static_cast<int>(i);
            continue;
        }
        if (side >= 4 || r != expect[side])
            throw InvalidInputError("vertex " + std::to_string(loop[i]) + " (" + role_name(r) +
                                    ") lies on the stack's " + names[std::min(side, 3)] +
                                    ": the boundary is not inlet, lower rib, outlet, upper rib");
        ++count[static_cast<std::size_t>(side)];
    }
    if (side != 4) throw InvalidInputError("the stack's outer boundary does not have four corners");
    f.c2 = corner_pos[1];
    f.c3 = corner_pos[2];
    f.c4 = corner_pos[3];
    f.loop = loop;
    // Positions on every layer; all must be set.
    f.ring.assign(static_cast<std::size_t>(f.L), {});
    f.outer.assign(static_cast<std::size_t>(f.L), {});
    for (int k = 0; k < f.L; ++k) {
        for (int i = 0; i < f.ni; ++i) f.ring[static_cast<std::size_t>(k)].push_back(P(k, i));
        for (int v : loop) f.outer[static_cast<std::size_t>(k)].push_back(P(k, v));
        for (const auto* poly : {&f.ring[static_cast<std::size_t>(k)], &f.outer[static_cast<std::size_t>(k)]})
            for (const Vec2& q : *poly)
                if (!std::isfinite(q.x()) || !std::isfinite(q.y()))
                    throw InvalidInputError(layer_name(k) + ": a boundary vertex has no position");
        if (signed_area(f.ring[static_cast<std::size_t>(k)]) <= 0.0)
            throw InvalidInputError(layer_name(k) + ": the O-grid ring is not counter-clockwise");
    }
    // The inlet and outlet nodes nearest the middle of their lines (reference layer).
    auto middle = [&](int from, int to) {
        const Vec2 a = f.outer[static_cast<std::size_t>(R)][static_cast<std::size_t>(from)];
        const Vec2 b =
            f.outer[static_cast<std::size_t>(R)][static_cast<std::size_t>(to % static_cast<int>(loop.size()))];
        const Vec2 mid = 0.5 * (a + b);
        int best = from + 1;
        for (int i = from + 1; i < to; ++i)
            if ((f.outer[static_cast<std::size_t>(R)][static_cast<std::size_t>(i)] - mid).norm() <
                (f.outer[static_cast<std::size_t>(R)][static_cast<std::size_t>(best)] - mid).norm())
                best = i;
        return best;
    };
    f.out_mid = middle(f.c2, f.c3);
    f.in_mid = middle(f.c4, static_cast<int>(loop.size()));
    return f;
}

// A divider candidate from ring index a to outer-loop position b.
struct Divider {
    int ring = 0, loop = 0;
};

class DividerSearch {
public:
    explicit DividerSearch(const Frame& f) : f_(f) {}

    // Signed sine of the angles the segment makes with the ring and the boundary, the smaller
    // of the two over all layers (negative: it leaves the ring inward or arrives from outside).
    double score(const Divider& d) const {
        double s = 1.0;
        const int ni = f_.ni, no = static_cast<int>(f_.loop.size());
        for (int k = 0; k < f_.L && s > -1.0; ++k) {
            const auto& ring = f_.ring[static_cast<std::size_t>(k)];
            const auto& outer = f_.outer[static_cast<std::size_t>(k)];
            const Vec2 p = ring[static_cast<std::size_t>(d.ring)], q = outer[static_cast<std::size_t>(d.loop)];
            const Vec2 dir = q - p;
            const double len = dir.norm();
            if (!(len > 0.0)) return -1.0;
            const Vec2 tr = (ring[static_cast<std::size_t>((d.ring + 1) % ni)] -
                             ring[static_cast<std::size_t>((d.ring + ni - 1) % ni)])
                                .normalized();
            const Vec2 tb = (outer[static_cast<std::size_t>((d.loop + 1) % no)] -
                             outer[static_cast<std::size_t>((d.loop + no - 1) % no)])
                                .normalized();
            s = std::min({s, -cross(tr, dir / len), cross(tb, -dir / len)});
        }
        return s;
    }

    // Whether the segment crosses the ring, the boundary or a chosen divider on any layer.
    bool clear(const Divider& d, const std::vector<Divider>& chosen) const {
        const int ni = f_.ni, no = static_cast<int>(f_.loop.size());
        for (int k = 0; k < f_.L; ++k) {
            const auto& ring = f_.ring[static_cast<std::size_t>(k)];
            const auto& outer = f_.outer[static_cast<std::size_t>(k)];
            const Vec2 p = ring[static_cast<std::size_t>(d.ring)], q = outer[static_cast<std::size_t>(d.loop)];
            for (int i = 0; i < ni; ++i) {
                const int j = (i + 1) % ni;
                if (i == d.ring || j == d.ring) continue;
                if (segments_intersect(p, q, ring[static_cast<std::size_t>(i)], ring[static_cast<std::size_t>(j)]))
                    return false;
            }
            for (int i = 0; i < no; ++i) {
                const int j = (i + 1) % no;
                if (i == d.loop || j == d.loop) continue;
                if (segments_intersect(p, q, outer[static_cast<std::size_t>(i)], outer[static_cast<std::size_t>(j)]))
                    return false;
            }
            for (const Divider& c : chosen) {
                if (c.ring == d.ring || c.loop == d.loop) return false;  // corners must be distinct
                if (segments_intersect(p, q, ring[static_cast<std::size_t>(c.ring)],
                                       outer[static_cast<std::size_t>(c.loop)]))
                    return false;
            }
        }
        return true;
    }

    // The best divider over ring offsets [r0, r1] from ring index `base` and loop positions
    // [b0, b1]: the highest score; among those within 80 % of it, the one whose ring node is
    // nearest `prefer` (an offset).
    Divider best(int base, int r0, int r1, int b0, int b1, int prefer, const std::vector<Divider>& chosen,
                 const char* what) const {
        // Scores are cheap, crossing checks are not. Per ring node, the boundary nodes in
        // order of decreasing score; the best score of a ring node is that of its first
        // candidate that crosses nothing.
        struct Option {
            double s;
            int off, b;
        };
        auto ring_of = [&](int off) { return ((base + off) % f_.ni + f_.ni) % f_.ni; };
        std::vector<std::vector<Option>> per_ring;
        std::vector<Option> all;
        for (int off = r0; off <= r1; ++off) {
            std::vector<Option> o;
            for (int b = b0; b <= b1; ++b) {
                const double s = score(Divider{ring_of(off), b});
                if (s > 0.1) o.push_back({s, off, b});
            }
            std::stable_sort(o.begin(), o.end(), [](const Option& x, const Option& y) { return x.s > y.s; });
            all.insert(all.end(), o.begin(), o.end());
            per_ring.push_back(std::move(o));
        }
        std::stable_sort(all.begin(), all.end(), [](const Option& x, const Option& y) { return x.s > y.s; });
        double top = -2.0;
        for (const Option& o : all)
            if (clear(Divider{ring_of(o.off), o.b}, chosen)) {
                top = o.s;
                break;
            }
        if (top < -1.0)
            throw MeshingError(std::string("no background-block divider ") + what +
                               " meets the ring and the boundary without crossing on every layer");
        // Among the ring nodes whose best score is within 80 % of the top, the one nearest
        // `prefer` (the smaller offset on a tie).
        std::vector<int> offs;
        for (int off = r0; off <= r1; ++off) offs.push_back(off);
        std::stable_sort(offs.begin(), offs.end(),
                         [&](int x, int y) { return std::abs(x - prefer) < std::abs(y - prefer); });
        for (int off : offs)
            for (const Option& o : per_ring[static_cast<std::size_t>(off - r0)]) {
                if (o.s < 0.8 * top) break;
                if (clear(Divider{ring_of(off), o.b}, chosen)) return Divider{ring_of(off), o.b};
            }
        throw MeshingError(std::string("internal: background-block divider ") + what + " lost");
    }

private:
    const Frame& f_;
};

double chord(const LayerStack& st, int k, const std::vector<int>& v) {
    double s = 0.0;
    for (std::size_t i = 1; i < v.size(); ++i)
        s += (st.point(k, OpenMesh::VertexHandle(v[i])) - st.point(k, OpenMesh::VertexHandle(v[i - 1]))).norm();
    return s;
}

}  // namespace

std::vector<int> outer_boundary(const LayerStack& stack) { return make_frame(stack).loop; }

BackgroundMesh::BackgroundMesh(const LayerStack& st, int reference, double spacing)
    : reference_(reference), stack_(&st) {
    if (reference < 0 || reference >= st.layer_count())
        throw InvalidInputError("layer " + std::to_string(reference) + " does not exist");
    const Frame f = make_frame(st);
    const int ni = f.ni, no = static_cast<int>(f.loop.size());
    const int te = ni / 2;
    DividerSearch search(f);
    std::vector<Divider> chosen;
    // D1 and D2: ring nodes within ni/8 of the leading and trailing edges, to the middles of
    // the inlet and the outlet.
    const int w = std::max(1, ni / 8);
    const Divider d1 = search.best(0, -w, w, f.in_mid, f.in_mid, 0, chosen, "from the leading edge to the inlet");
    chosen.push_back(d1);
    const Divider d2 = search.best(te, -w, w, f.out_mid, f.out_mid, 0, chosen, "from the trailing edge to the outlet");
    chosen.push_back(d2);
    // Ring offsets from D1's node: the lower side runs to D2's node, the upper side beyond.
    const int lower_len = ((d2.ring - d1.ring) % ni + ni) % ni;
    const int upper_len = ni - lower_len;
    if (lower_len < 4 || upper_len < 4)
        throw MeshingError("the O-grid ring has too few nodes between its leading and trailing edges");
    // D3 (lower side near the leading edge) and D5 (near the trailing edge), to the lower rib.
    const Divider d3 = search.best(d1.ring, 1, lower_len / 2 - 1, 1, f.c2 - 2, 1, chosen,
                                   "from the ring's lower side near the leading edge to the lower rib");
    chosen.push_back(d3);
    const int off3 = ((d3.ring - d1.ring) % ni + ni) % ni;
    const Divider d5 =
        search.best(d1.ring, std::max(off3 + 1, lower_len / 2), lower_len - 1, d3.loop + 1, f.c2 - 1, lower_len - 1,
                    chosen, "from the ring's lower side near the trailing edge to the lower rib");
    chosen.push_back(d5);
    // D6 (upper side near the trailing edge) and D4 (near the leading edge), to the upper rib,
    // which the loop runs from the outlet to the inlet.
    const Divider d6 = search.best(d2.ring, 1, upper_len / 2 - 1, f.c3 + 1, f.c4 - 2, 1, chosen,
                                   "from the ring's upper side near the trailing edge to the upper rib");
    chosen.push_back(d6);
    const int off6 = ((d6.ring - d2.ring) % ni + ni) % ni;
    const Divider d4 =
        search.best(d2.ring, std::max(off6 + 1, upper_len / 2), upper_len - 1, d6.loop + 1, f.c4 - 1, upper_len - 1,
                    chosen, "from the ring's upper side near the leading edge to the upper rib");
    const Divider all[6] = {d1, d2, d3, d4, d5, d6};
    for (int i = 0; i < 6; ++i)
        dividers_[static_cast<std::size_t>(i)] = {all[i].ring, f.loop[static_cast<std::size_t>(all[i].loop)]};

    // Chains of stack vertices.
    auto arc = [&](int from, int to) {  // ring, increasing index (cyclic), from -> to
        std::vector<int> v{from};
        for (int i = from; i != to;) {
            i = (i + 1) % ni;
            v.push_back(i);
        }
        return v;
    };
    auto rev = [](std::vector<int> v) {
        std::reverse(v.begin(), v.end());
        return v;
    };
    auto outer = [&](int from, int to) {  // outer loop positions, increasing (cyclic)
        std::vector<int> v{f.loop[static_cast<std::size_t>(from)]};
        for (int i = from; i != to;) {
            i = (i + 1) % no;
            v.push_back(f.loop[static_cast<std::size_t>(i)]);
        }
        return v;
    };
    auto seg = [&](const Divider& d) { return std::vector<int>{d.ring, f.loop[static_cast<std::size_t>(d.loop)]}; };
    // Divider legs run ring -> boundary; the blocks use them in either direction.
    const std::vector<int> D1 = rev(seg(d1)), D2 = seg(d2), D3 = rev(seg(d3)), D4 = seg(d4), D5 = rev(seg(d5)),
                           D6 = seg(d6);  // as the blocks use them
    const std::vector<int> rib_lo1 = outer(0, d3.loop), rib_lo2 = outer(d3.loop, d5.loop),
                           rib_lo3 = outer(d5.loop, f.c2);
    const std::vector<int> rib_up3 = rev(outer(f.c3, d6.loop)), rib_up2 = rev(outer(d6.loop, d4.loop)),
                           rib_up1 = rev(outer(d4.loop, f.c4));  // each upstream to downstream
    const std::vector<int> in_lo = rev(outer(f.in_mid, 0)), in_up = rev(outer(f.c4, f.in_mid));
    const std::vector<int> out_lo = outer(f.c2, f.out_mid), out_up = outer(f.out_mid, f.c3);
    const std::vector<int> arc13 = arc(d1.ring, d3.ring), arc35 = arc(d3.ring, d5.ring), arc52 = arc(d5.ring, d2.ring),
                           arc26 = arc(d2.ring, d6.ring), arc64 = arc(d6.ring, d4.ring), arc41 = arc(d4.ring, d1.ring);

    // Counts: cells of about `spacing` on the reference layer, equal on opposite sides.
    if (spacing <= 0.0) {
        std::vector<int> loop_ring = arc(0, ni - 1);
        loop_ring.push_back(0);
        spacing = chord(st, reference, loop_ring) / ni;
    }
    if (!(spacing > 0.0) || !std::isfinite(spacing))
        throw InvalidInputError("the background cell size must be positive");
    auto cells = [&](std::initializer_list<const std::vector<int>*> legs) {
        double len = 0.0;
        for (const auto* l : legs) len = std::max(len, chord(st, reference, *l));
        const double n = std::ceil(len / spacing - 1e-9);
        if (!(n < 1e6)) throw InvalidInputError("the background mesh would need more than 1e6 cells along one side");
        return std::max(1, static_cast<int>(n));
    };
    const int A = cells({&D1, &rib_lo1, &rib_up1}), B = cells({&D2, &rib_lo3, &rib_up3});
    const int C = cells({&D3, &D5}), D = cells({&D4, &D6});
    const int E = cells({&arc35, &rib_lo2}), F = cells({&arc64, &rib_up2});
    const int G = cells({&arc13}), H = cells({&arc41}), I = cells({&arc52}), J = cells({&arc26});
    auto leg = [](std::vector<int> v, int n) { return Leg{std::move(v), n}; };
    using Side = std::vector<Leg>;
    auto block = [&](const char* name, Side bottom, Side right, Side top, Side left) {
        Block b;
        b.name = name;
        b.sides = {std::move(bottom), std::move(right), std::move(top), std::move(left)};
        blocks_.push_back(std::move(b));
    };
    block("upstream lower", {leg(rib_lo1, A)}, {leg(D3, C), leg(rev(arc13), G)}, {leg(D1, A)}, {leg(in_lo, C + G)});
    block("upstream upper", {leg(D1, A)}, {leg(rev(arc41), H), leg(D4, D)}, {leg(rib_up1, A)}, {leg(in_up, D + H)});
    block("passage lower", {leg(rib_lo2, E)}, {leg(D5, C)}, {leg(arc35, E)}, {leg(D3, C)});
    block("passage upper", {leg(rev(arc64), F)}, {leg(D6, D)}, {leg(rib_up2, F)}, {leg(D4, D)});
    block("downstream lower", {leg(rib_lo3, B)}, {leg(out_lo, C + I)}, {leg(D2, B)}, {leg(D5, C), leg(arc52, I)});
    block("downstream upper", {leg(D2, B)}, {leg(out_up, D + J)}, {leg(rib_up3, B)}, {leg(arc26, J), leg(D6, D)});
    plans_.resize(blocks_.size());
    for (std::size_t b = 0; b < blocks_.size(); ++b) plan_block(st, blocks_[b], plans_[b]);
}

void BackgroundMesh::plan_block(const LayerStack& st, Block& block, Plan& plan) const {
    const int R = reference_;
    auto P = [&](int v) { return st.point(R, OpenMesh::VertexHandle(v)); };
    for (int s = 0; s < 4; ++s) {
        std::vector<SidePoint>& out = plan.side[static_cast<std::size_t>(s)];
        for (const Leg& l : block.sides[static_cast<std::size_t>(s)]) {
            std::vector<double> t{0.0};
            for (std::size_t i = 1; i < l.vertices.size(); ++i)
                t.push_back(t.back() + (P(l.vertices[i]) - P(l.vertices[i - 1])).norm());
            if (!(t.back() > 0.0))
                throw MeshingError("background block '" + block.name + "' has a side of zero length");
            for (double& x : t) x /= t.back();
            for (int c = out.empty() ? 0 : 1; c <= l.cells; ++c) {
                if (c == l.cells) {
                    out.push_back({l.vertices.back(), l.vertices.back(), 0.0});
                    continue;
                }
                const double x = static_cast<double>(c) / l.cells;
                std::size_t i = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), x) - t.begin());
                i = std::clamp<std::size_t>(i, 1, t.size() - 1) - 1;
                out.push_back({l.vertices[i], l.vertices[i + 1], (x - t[i]) / (t[i + 1] - t[i])});
            }
        }
    }
    block.ni = static_cast<int>(plan.side[0].size()) - 1;
    block.nj = static_cast<int>(plan.side[1].size()) - 1;
    if (block.ni != static_cast<int>(plan.side[2].size()) - 1 || block.nj != static_cast<int>(plan.side[3].size()) - 1)
        throw MeshingError("internal: background block '" + block.name + "' has unequal opposite sides");
    // TFI weights from the reference layer's arc-length fractions of the side points.
    auto fractions = [&](const std::vector<SidePoint>& side) {
        std::vector<double> f{0.0};
        auto at = [&](const SidePoint& p) -> Vec2 { return (1.0 - p.w) * P(p.a) + p.w * P(p.b); };
        for (std::size_t i = 1; i < side.size(); ++i) f.push_back(f.back() + (at(side[i]) - at(side[i - 1])).norm());
        for (double& x : f) x /= f.back();
        return f;
    };
    const std::vector<double> fb = fractions(plan.side[0]), fr = fractions(plan.side[1]), ft = fractions(plan.side[2]),
                              fl = fractions(plan.side[3]);
    plan.xi_eta.resize(static_cast<std::size_t>((block.ni + 1) * (block.nj + 1)));
    for (int j = 0; j <= block.nj; ++j)
        for (int i = 0; i <= block.ni; ++i) {
            const double b = fb[static_cast<std::size_t>(i)], t = ft[static_cast<std::size_t>(i)];
            const double l = fl[static_cast<std::size_t>(j)], r = fr[static_cast<std::size_t>(j)];
            const double xi = (b + l * (t - b)) / (1.0 - (r - l) * (t - b));
            const double eta = l + xi * (r - l);
            plan.xi_eta[static_cast<std::size_t>(i + (block.ni + 1) * j)] = {xi, eta};
        }
}

std::vector<Vec2> BackgroundMesh::grid(int k, int b) const {
    const Block& block = blocks_[static_cast<std::size_t>(b)];
    const Plan& plan = plans_[static_cast<std::size_t>(b)];
    const auto& q = stack_->coordinates(k);
    auto at = [&](const SidePoint& p) {
        const auto& a = q[static_cast<std::size_t>(p.a)];
        const auto& c = q[static_cast<std::size_t>(p.b)];
        return Vec2((1.0 - p.w) * a[0] + p.w * c[0], (1.0 - p.w) * a[1] + p.w * c[1]);
    };
    const int ni = block.ni, nj = block.nj;
    std::vector<Vec2> B(static_cast<std::size_t>(ni + 1)), T(B.size()), Lf(static_cast<std::size_t>(nj + 1)),
        Rt(Lf.size());
    for (int i = 0; i <= ni; ++i) {
        B[static_cast<std::size_t>(i)] = at(plan.side[0][static_cast<std::size_t>(i)]);
        T[static_cast<std::size_t>(i)] = at(plan.side[2][static_cast<std::size_t>(i)]);
    }
    for (int j = 0; j <= nj; ++j) {
        Rt[static_cast<std::size_t>(j)] = at(plan.side[1][static_cast<std::size_t>(j)]);
        Lf[static_cast<std::size_t>(j)] = at(plan.side[3][static_cast<std::size_t>(j)]);
    }
    const Vec2 p00 = B.front(), p10 = B.back(), p01 = T.front(), p11 = T.back();
    std::vector<Vec2> g(static_cast<std::size_t>((ni + 1) * (nj + 1)));
    for (int j = 0; j <= nj; ++j)
        for (int i = 0; i <= ni; ++i) {
            Vec2& out = g[static_cast<std::size_t>(i + (ni + 1) * j)];
            if (j == 0)
                out = B[static_cast<std::size_t>(i)];
            else if (j == nj)
                out = T[static_cast<std::size_t>(i)];
            else if (i == 0)
                out = Lf[static_cast<std::size_t>(j)];
            else if (i == ni)
                out = Rt[static_cast<std::size_t>(j)];
            else {
                const auto [xi, eta] = plan.xi_eta[static_cast<std::size_t>(i + (ni + 1) * j)];
                out =
                    (1.0 - eta) * B[static_cast<std::size_t>(i)] + eta * T[static_cast<std::size_t>(i)] +
                    (1.0 - xi) * Lf[static_cast<std::size_t>(j)] + xi * Rt[static_cast<std::size_t>(j)] -
                    ((1.0 - xi) * (1.0 - eta) * p00 + xi * (1.0 - eta) * p10 + xi * eta * p11 + (1.0 - xi) * eta * p01);
            }
        }
    return g;
}

std::vector<std::vector<Vec2>> BackgroundMesh::grids(int k) const {
    std::vector<std::vector<Vec2>> g;
    for (int b = 0; b < block_count(); ++b) g.push_back(grid(k, b));
    return g;
}

namespace {
std::array<Vec2, 4> cell_of(const BackgroundMesh::Block& bl, const std::vector<Vec2>& g, int i, int j) {
    const int w = bl.ni + 1;
    return {g[static_cast<std::size_t>(i + w * j)], g[static_cast<std::size_t>(i + 1 + w * j)],
            g[static_cast<std::size_t>(i + 1 + w * (j + 1))], g[static_cast<std::size_t>(i + w * (j + 1))]};
}
}  // namespace

int BackgroundMesh::folded_cells(const BackgroundMesh& bg, const std::vector<std::vector<Vec2>>& grids) {
    int n = 0;
    for (int b = 0; b < bg.block_count(); ++b) {
        const Block& bl = bg.block(b);
        for (int j = 0; j < bl.nj; ++j)
            for (int i = 0; i < bl.ni; ++i) {
                const auto c = cell_of(bl, grids[static_cast<std::size_t>(b)], i, j);
                bool ok = true;
                for (int r = 0; r < 4; ++r)
                    ok = ok && cross(c[static_cast<std::size_t>((r + 1) % 4)] - c[static_cast<std::size_t>(r)],
                                     c[static_cast<std::size_t>((r + 3) % 4)] - c[static_cast<std::size_t>(r)]) > 0.0;
                n += ok ? 0 : 1;
            }
    }
    return n;
}

BackgroundMesh::Locator::Locator(const BackgroundMesh& bg, std::vector<std::vector<Vec2>> grids)
    : bg_(&bg), grids_(std::move(grids)) {
    lo_ = Vec2(1e300, 1e300);
    hi_ = Vec2(-1e300, -1e300);
    for (const auto& g : grids_)
        for (const Vec2& p : g) {
            lo_ = lo_.cwiseMin(p);
            hi_ = hi_.cwiseMax(p);
        }
    for (int b = 0; b < bg.block_count(); ++b)
        for (int j = 0; j < bg.block(b).nj; ++j)
            for (int i = 0; i < bg.block(b).ni; ++i) cells_.push_back({b, i, j});
    const double n = std::max<double>(1.0, static_cast<double>(cells_.size()));
    const Vec2 ext = (hi_ - lo_).cwiseMax(Vec2(1e-300, 1e-300));
    nx_ = std::clamp(static_cast<int>(std::sqrt(n * ext.x() / ext.y())), 1, 4096);
    ny_ = std::clamp(static_cast<int>(n / nx_), 1, 4096);
    buckets_.assign(static_cast<std::size_t>(nx_ * ny_), {});
    for (std::size_t c = 0; c < cells_.size(); ++c) {
        const auto& [b, i, j] = cells_[c];
        const auto q = cell_of(bg.block(b), grids_[static_cast<std::size_t>(b)], i, j);
        Vec2 a = q[0], z = q[0];
        for (const Vec2& p : q) {
            a = a.cwiseMin(p);
            z = z.cwiseMax(p);
        }
        auto bx = [&](double x) { return std::clamp(static_cast<int>((x - lo_.x()) / ext.x() * nx_), 0, nx_ - 1); };
        auto by = [&](double y) { return std::clamp(static_cast<int>((y - lo_.y()) / ext.y() * ny_), 0, ny_ - 1); };
        for (int y = by(a.y()); y <= by(z.y()); ++y)
            for (int x = bx(a.x()); x <= bx(z.x()); ++x)
                buckets_[static_cast<std::size_t>(x + nx_ * y)].push_back(static_cast<int>(c));
    }
}

std::optional<BackgroundLocation> BackgroundMesh::Locator::try_cell(int c, const Vec2& x, double& outside) const {
    const auto& [b, i, j] = cells_[static_cast<std::size_t>(c)];
    const auto q = cell_of(bg_->block(b), grids_[static_cast<std::size_t>(b)], i, j);
    const auto uv = invert_bilinear(q, x);
    if (!uv) return std::nullopt;
    outside = std::max({0.0, -uv->x(), uv->x() - 1.0, -uv->y(), uv->y() - 1.0});
    return BackgroundLocation{b, i, j, uv->x(), uv->y()};
}

std::optional<BackgroundLocation> BackgroundMesh::Locator::locate(const Vec2& x) const {
    const Vec2 ext = (hi_ - lo_).cwiseMax(Vec2(1e-300, 1e-300));
    const int cx = static_cast<int>(std::floor((x.x() - lo_.x()) / ext.x() * nx_));
    const int cy = static_cast<int>(std::floor((x.y() - lo_.y()) / ext.y() * ny_));
    std::optional<BackgroundLocation> best;
    double best_out = std::numeric_limits<double>::infinity();
    for (int ring = 0; ring <= 2; ++ring) {
        for (int y = cy - ring; y <= cy + ring; ++y)
            for (int xx = cx - ring; xx <= cx + ring; ++xx) {
                if (std::max(std::abs(y - cy), std::abs(xx - cx)) != ring) continue;
                if (xx < 0 || y < 0 || xx >= nx_ || y >= ny_) continue;
                for (int c : buckets_[static_cast<std::size_t>(xx + nx_ * y)]) {
                    double out = 0.0;
                    const auto at = try_cell(c, x, out);
                    if (at && out < best_out) {
                        best_out = out;
                        best = at;
                        if (out <= 1e-12) return best;
                    }
                }
            }
        if (best && ring >= 1) break;
    }
    // Nothing close: a point in a boundary sliver is at most a fraction of a cell outside.
    if (best && best_out > 0.5) return std::nullopt;
    return best;
}

Vec2 BackgroundMesh::evaluate(const std::vector<std::vector<Vec2>>& grids, const BackgroundLocation& at) const {
    const auto q = cell_of(block(at.block), grids[static_cast<std::size_t>(at.block)], at.i, at.j);
    return bilinear(q, at.u, at.v);
}

}  // namespace turbo
