#include "turbo/smooth.h"

#include "turbo/error.h"
#include "turbo/quality.h"
#include "turbo/submesh.h"

#include "chosen_layers.h"
#include "parallel.h"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <map>
#include <mutex>

namespace turbo {

namespace {

// ---------------------------------------------------------------------------------------------
// The plan: which nodes move and how, from the topology and the roles alone (so it is built
// once and serves every layer).

enum class Kind { interior, periodic, slide };

struct Item {
    Kind kind = Kind::interior;
    int node = -1;
    int partner = -1;       // periodic: the partner that moves with the node
    std::vector<int> ring;  // interior: closed fan; periodic: node's open fan then the
                            // partner's inner fan nodes (from `split` on, shifted by one
                            // pitch); slide: the open fan from one line neighbour to the other
    std::size_t split = 0;
    std::vector<int> faces;  // every triangle the move changes
    // periodic: the node's rib neighbours a, b (its open fan's ends) and their other rib
    // neighbours a2, b2 (-1 where a or b ends the rib): the turns at a, node and b move with it.
    std::array<int, 4> rib{-1, -1, -1, -1};
};

// The far edge (a, b) of every triangle (v, a, b) around each vertex, counter-clockwise.
using FarEdges = std::vector<std::vector<std::pair<int, int>>>;

FarEdges far_edges(std::size_t n, const std::vector<std::array<int, 3>>& tri,
                   std::vector<std::vector<int>>* faces_of = nullptr, const std::vector<char>* only = nullptr) {
    FarEdges far(n);
    if (faces_of) faces_of->assign(n, {});
    for (std::size_t f = 0; f < tri.size(); ++f)
        for (int i = 0; i < 3; ++i) {
            const auto v = static_cast<std::size_t>(tri[f][static_cast<std::size_t>(i)]);
            if (only && !(*only)[v]) continue;
            far[v].push_back(
                {tri[f][static_cast<std::size_t>((i + 1) % 3)], tri[f][static_cast<std::size_t>((i + 2) % 3)]});
            if (faces_of) (*faces_of)[v].push_back(static_cast<int>(f));
        }
    return far;
}

// Orders the far edges of one vertex into its fan. A closed fan gives its ring (one node per
// triangle); an open one the chain from the first boundary neighbour to the last (one more).
// False if the triangles do not form exactly one fan.
bool fan(const std::vector<std::pair<int, int>>& far, std::vector<int>& out, bool& closed) {
    out.clear();
    if (far.empty()) return false;
    std::size_t start = 0;
    closed = true;
    for (std::size_t i = 0; i < far.size() && closed; ++i) {
        bool is_second = false;
        for (const auto& e : far) is_second |= e.second == far[i].first;
        if (!is_second) {
            start = i;
            closed = false;
        }
    }
    std::vector<char> used(far.size(), 0);
    std::size_t at = start;
    out.push_back(far[at].first);
    for (std::size_t n = 0; n < far.size(); ++n) {
        used[at] = 1;
        out.push_back(far[at].second);
        if (n + 1 == far.size()) break;
        std::size_t next = far.size();
        for (std::size_t i = 0; i < far.size(); ++i)
            if (!used[i] && far[i].first == far[at].second) {
                if (next != far.size()) return false;  // two ways on: not one fan
                next = i;
            }
        if (next == far.size()) return false;
        at = next;
    }
    if (closed) {
        if (out.back() != out.front()) return false;
        out.pop_back();
    }
    return true;
}

struct Plan {
    std::vector<std::array<int, 3>> triangles;
    std::vector<Item> items;
    std::vector<int> scored;  // the triangles the report scores when only some nodes move; empty: all
    // Per vertex: the items whose visit reads it (a vertex of their triangles or of their ring),
    // so a move marks exactly the items that would decide differently now.
    std::vector<std::vector<int>> watchers;
};

Plan make_plan(std::vector<std::array<int, 3>> tri, const std::vector<VertexRole>& role,
               const std::vector<int>& partner, const SmoothOptions& o) {
    Plan plan;
    std::vector<int> ends;
    // The rib neighbour of a (a lower-rib node) other than v: an end of a's open fan; -1 if a
    // ends the rib (a corner) or its fan is not one open fan.
    auto rib_beyond = [&](const FarEdges& far, int a, int v) {
        if (role[static_cast<std::size_t>(a)] != VertexRole::periodic_lower) return -1;
        bool closed = false;
        if (!fan(far[static_cast<std::size_t>(a)], ends, closed) || closed) return -1;
        return ends.front() == v ? ends.back() : ends.back() == v ? ends.front() : -1;
    };
    plan.triangles = std::move(tri);
    const std::size_t n = role.size();
    std::vector<int> chain, other;
    auto contains = [](const std::vector<int>& c, int v) { return std::find(c.begin(), c.end(), v) != c.end(); };
    std::vector<char> wanted(n, o.nodes.empty() ? 1 : 0);
    for (int v : o.nodes)
        if (v >= 0 && static_cast<std::size_t>(v) < n) {
            wanted[static_cast<std::size_t>(v)] = 1;
            const int p = partner[static_cast<std::size_t>(v)];
            if (p >= 0 && static_cast<std::size_t>(p) < n) wanted[static_cast<std::size_t>(p)] = 1;
        }
    // The fans and faces of the wanted vertices and their partners only (all that the items
    // below read).
    std::vector<char> needed = wanted;
    if (!o.nodes.empty()) {
        for (std::size_t v = 0; v < n; ++v)
            if (wanted[v] && partner[v] >= 0 && static_cast<std::size_t>(partner[v]) < n)
                needed[static_cast<std::size_t>(partner[v])] = 1;
        // A periodic node's neighbours (its rib neighbours among them, whose fans give theirs).
        for (const auto& t : plan.triangles)
            for (int v : t)
                if (wanted[static_cast<std::size_t>(v)] &&
                    role[static_cast<std::size_t>(v)] == VertexRole::periodic_lower)
                    for (int w : t) needed[static_cast<std::size_t>(w)] = 1;
    }
    std::vector<std::vector<int>> faces_of;
    const FarEdges far = far_edges(n, plan.triangles, &faces_of, o.nodes.empty() ? nullptr : &needed);
    for (std::size_t v = 0; v < n; ++v) {
        if (!wanted[v]) continue;
        bool closed = false;
        if (!fan(far[v], chain, closed)) continue;
        Item it;
        it.node = static_cast<int>(v);
        it.faces = faces_of[v];
        switch (role[v]) {
            case VertexRole::interior:
                if (!closed) continue;
                it.ring = chain;
                break;
            case VertexRole::periodic_lower: {
                if (!o.periodic || closed) continue;
                const int w = partner[v];
                if (w < 0 || static_cast<std::size_t>(w) >= n ||
                    role[static_cast<std::size_t>(w)] != VertexRole::periodic_upper ||
                    partner[static_cast<std::size_t>(w)] != static_cast<int>(v))
                    continue;
                bool wclosed = false;
                if (!fan(far[static_cast<std::size_t>(w)], other, wclosed) || wclosed) continue;
                // The partner's fan, shifted down one pitch, closes the node's: its ends are the
                // partners of the node's ends.
                if (partner[static_cast<std::size_t>(other.front())] != chain.back() ||
                    partner[static_cast<std::size_t>(other.back())] != chain.front())
                    continue;
                if (contains(chain, w) || contains(other, static_cast<int>(v))) continue;
                it.kind = Kind::periodic;
                it.partner = w;
                it.rib = {chain.front(), chain.back(), rib_beyond(far, chain.front(), static_cast<int>(v)),
                          rib_beyond(far, chain.back(), static_cast<int>(v))};
                it.ring = chain;
                it.split = chain.size();
                it.ring.insert(it.ring.end(), other.begin() + 1, other.end() - 1);
                const auto& wf = faces_of[static_cast<std::size_t>(w)];
                it.faces.insert(it.faces.end(), wf.begin(), wf.end());
                break;
            }
            case VertexRole::inlet:
            case VertexRole::outlet: {
                if (!o.slide || closed) continue;
                auto on_line = [&](int u) {
                    const VertexRole r = role[static_cast<std::size_t>(u)];
                    return r == role[v] || r == VertexRole::corner;
                };
                if (!on_line(chain.front()) || !on_line(chain.back())) continue;
                it.kind = Kind::slide;
                it.ring = chain;
                break;
            }
            default:
                continue;
        }
        plan.items.push_back(std::move(it));
    }
    plan.watchers.assign(n, {});
    std::vector<int> w;
    for (std::size_t i = 0; i < plan.items.size(); ++i) {
        w.clear();
        for (int f : plan.items[i].faces)
            for (int v : plan.triangles[static_cast<std::size_t>(f)]) w.push_back(v);
        for (int v : plan.items[i].ring) w.push_back(v);
        for (int v : plan.items[i].rib)
            if (v >= 0) w.push_back(v);
        std::sort(w.begin(), w.end());
        w.erase(std::unique(w.begin(), w.end()), w.end());
        for (int v : w) plan.watchers[static_cast<std::size_t>(v)].push_back(static_cast<int>(i));
    }
    if (!o.nodes.empty()) {
        for (const Item& it : plan.items) plan.scored.insert(plan.scored.end(), it.faces.begin(), it.faces.end());
        std::sort(plan.scored.begin(), plan.scored.end());
        plan.scored.erase(std::unique(plan.scored.begin(), plan.scored.end()), plan.scored.end());
    }
    return plan;
}

// ---------------------------------------------------------------------------------------------
// Smoothing one layer's positions.

// For a ring whose triangles with x are all positive: whether it goes around x once. Each edge
// then turns less than half a turn counter-clockwise about x, so it crosses the ray from x
// toward +m' at most once, upward; the crossings count the turns.
bool winds_once(const std::vector<Vec2>& ring, const Vec2& x) {
    int crossings = 0;
    for (std::size_t i = 0; i < ring.size(); ++i) {
        const double ya = ring[i].y(), yb = ring[(i + 1) % ring.size()].y();
        crossings += ya < x.y() && yb >= x.y();
    }
    return crossings == 1;
}

// Distance from x along the unit direction d to the boundary of the convex polygon k (x inside).
double distance_to_exit(const std::vector<Vec2>& k, const Vec2& x, const Vec2& d) {
    double t = 1e300;
    for (std::size_t i = 0; i < k.size(); ++i) {
        const Vec2 a = k[i], e = k[(i + 1) % k.size()] - a;
        if (cross(e, d) >= 0.0) continue;  // the ray does not leave through this edge
        t = std::min(t, cross(a - x, e) / cross(d, e));
    }
    return t < 1e300 ? std::max(0.0, t) : 0.0;
}

bool in_kernel(const std::vector<Vec2>& k, const Vec2& x) {
    for (std::size_t i = 0; i < k.size(); ++i)
        if (cross(k[(i + 1) % k.size()] - k[i], x - k[i]) < 0.0) return false;
    return true;
}

class LayerSmoother {
public:
    LayerSmoother(const Plan& plan, std::vector<Vec2>& x, const SmoothOptions& o) : plan_(plan), x_(x), o_(o) {}

    // With \p idle and \p empty (per vertex, SmoothMemory's): the nodes marked idle start
    // skipped, with their empty-kernel verdicts; both are updated at the end.
    SmoothReport run(std::vector<char>* idle = nullptr, std::vector<char>* empty = nullptr) {
        SmoothReport rep;
        rep.movable = static_cast<int>(plan_.items.size());
        prepare();
        if (idle)
            for (std::size_t n = 0; n < plan_.items.size(); ++n) {
                const auto v = static_cast<std::size_t>(plan_.items[n].node);
                dirty_[n] = !(*idle)[v];
                last_empty_[n] = (*empty)[v];
            }
        fair_ribs();
        rep = sweeps(rep);
        if (idle)
            for (std::size_t n = 0; n < plan_.items.size(); ++n) {
                const auto v = static_cast<std::size_t>(plan_.items[n].node);
                // A visit also reads the periodic offset or the sliding line, which a run sets
                // once at its start: the next run, setting them from the points as they are
                // now, must find them the same (a pair's offset can change by rounding when
                // the node moves, a line when its neighbours move).
                Vec2 offset, dir;
                char usable = 1;
                setup(n, offset, dir, usable);
                (*idle)[v] = usable_[n] && !dirty_[n] && usable == usable_[n] && offset == offset_[n] && dir == dir_[n];
                (*empty)[v] = last_empty_[n];
            }
        return rep;
    }

private:
    // With tuning.fair_ribs: where the rib turns by more than the limit at a periodic pair's
    // node or its rib neighbours (as the relaxation's slack can leave it), the pair moves
    // toward the midpoint of its rib neighbours, as far as lowers the largest of those turns
    // with none of its triangles worse than both they are and the layer's worst; sweeps until
    // nothing moves (at most 20). The smoothing sweeps then hold every turn within the limit or
    // where it is.
    void fair_ribs() {
        if (!o_.tuning.fair_ribs || !(o_.tuning.rib_turn > 0.0)) return;
        double layer_min = 1.0;
        int inverted = 0;
        layer_quality(layer_min, inverted);
        for (int sweep = 0; sweep < 20; ++sweep) {
            bool moved = false;
            for (std::size_t n = 0; n < plan_.items.size(); ++n) {
                const Item& it = plan_.items[n];
                if (it.kind != Kind::periodic || !usable_[n]) continue;
                const Vec2 x = at(it.node);
                double turn[3];
                rib_turns(it, x, turn);
                const double worst = std::max({turn[0], turn[1], turn[2]});
                if (!(worst > o_.tuning.rib_turn)) continue;
                const Vec2 mid = 0.5 * (at(it.rib[0]) + at(it.rib[1]));
                const double bar = std::min(value(n, x), layer_min);
                for (double w = 1.0; w > 0.05; w *= 0.5) {
                    const Vec2 y = x + w * (mid - x);
                    rib_turns(it, y, turn);
                    if (!(std::max({turn[0], turn[1], turn[2]}) < worst) || !(value(n, y) > bar)) continue;
                    place(n, y);
                    moved = true;
                    break;
                }
            }
            if (!moved) break;
        }
    }

    // Item n's node (and partner) to y, then as mark_moved().
    void place(std::size_t n, const Vec2& y) {
        const Item& it = plan_.items[n];
        x_[static_cast<std::size_t>(it.node)] = y;
        if (it.kind == Kind::periodic) x_[static_cast<std::size_t>(it.partner)] = y + offset_[n];
        mark_moved(n);
    }

    // Item n's node (and partner) moved: the items that read them marked, its triangles rescored.
    void mark_moved(std::size_t n) {
        const Item& it = plan_.items[n];
        for (int w : plan_.watchers[static_cast<std::size_t>(it.node)]) dirty_[static_cast<std::size_t>(w)] = 1;
        if (it.kind == Kind::periodic)
            for (int w : plan_.watchers[static_cast<std::size_t>(it.partner)]) dirty_[static_cast<std::size_t>(w)] = 1;
        for (int f : it.faces) tau_[static_cast<std::size_t>(f)] = triangle_tau(f);
    }

    SmoothReport sweeps(SmoothReport rep) {
        layer_quality(rep.min_tau_before, rep.inverted_before);
        double last = rep.min_tau_before;
        for (int sweep = 0; sweep < o_.iterations; ++sweep) {
            double largest = 0.0;
            rep.empty_kernels = 0;
            rep.empty_kernel_nodes.clear();
            for (std::size_t n = 0; n < plan_.items.size(); ++n) {
                if (!usable_[n]) continue;
                // A node whose last visit left it in place, with nothing it looks at moved since,
                // would stay again: skipped, its empty-kernel verdict repeated. Exact: visits are
                // a function of the node's submesh alone.
                if (!dirty_[n]) {
                    if (last_empty_[n]) {
                        ++rep.empty_kernels;
                        rep.empty_kernel_nodes.push_back(plan_.items[n].node);
                    }
                    continue;
                }
                dirty_[n] = 0;
                const int empty_before = rep.empty_kernels;
                const double moved = visit(n, rep);
                last_empty_[n] = rep.empty_kernels > empty_before;
                if (moved > 0.0) mark_moved(n);
                largest = std::max(largest, moved);
            }
            ++rep.sweeps;
            double now = 0.0;
            int inverted = 0;
            layer_quality(now, inverted);
            rep.min_tau_per_sweep.push_back(now);
            const bool settled = largest <= o_.tolerance && std::abs(now - last) <= o_.tau_tolerance;
            last = now;
            if (settled) break;
        }
        layer_quality(rep.min_tau_after, rep.inverted_after);
        return rep;
    }

    // Per layer: the periodic offsets and the sliding lines.
    void prepare() {
        const std::size_t n = plan_.items.size();
        offset_.assign(n, Vec2::Zero());
        dir_.assign(n, Vec2::Zero());
        usable_.assign(n, 1);
        dirty_.assign(n, 1);
        last_empty_.assign(n, 0);
        tau_.resize(plan_.triangles.size());
        for (std::size_t f = 0; f < tau_.size(); ++f) tau_[f] = triangle_tau(static_cast<int>(f));
        for (std::size_t i = 0; i < n; ++i) setup(i, offset_[i], dir_[i], usable_[i]);
    }

    // Item i's periodic offset or sliding line from the points as they are.
    void setup(std::size_t i, Vec2& offset, Vec2& dir, char& usable) const {
        const Item& it = plan_.items[i];
        offset = dir = Vec2::Zero();
        usable = 1;
        if (it.kind == Kind::periodic) {
            offset = at(it.partner) - at(it.node);
        } else if (it.kind == Kind::slide) {
            const Vec2 a = at(it.ring.front()), b = at(it.ring.back());
            const double len = (b - a).norm();
            // The node must lie on the line through its two line neighbours.
            if (!(len > 0.0) || std::abs(cross(b - a, at(it.node) - a)) > 1e-12 * len * len) {
                usable = 0;
                return;
            }
            dir = (b - a) / len;
        }
    }

    const Vec2& at(int v) const { return x_[static_cast<std::size_t>(v)]; }

    double triangle_tau(int f) const {
        const auto& t = plan_.triangles[static_cast<std::size_t>(f)];
        return tau(at(t[0]), at(t[1]), at(t[2]));
    }

    // From the triangles' tau as of now (kept up to date by the moves).
    void layer_quality(double& min_tau, int& inverted) const {
        min_tau = 1.0;
        inverted = 0;
        auto score = [&](double q) {
            min_tau = std::min(min_tau, q);
            inverted += q <= 0.0;
        };
        if (plan_.scored.empty()) {
            for (const double q : tau_) score(q);
        } else {
            for (int f : plan_.scored) score(tau_[static_cast<std::size_t>(f)]);
        }
    }

    // The smallest tau of the triangles item n changes, with its node at y (and the partner at
    // y + offset), each triangle evaluated in its own corner order as the layer's quality is.
    double value(std::size_t n, const Vec2& y) const {
        const Item& it = plan_.items[n];
        const Vec2 yp = y + offset_[n];
        double m = 1.0;
        for (int f : it.faces) m = std::min(m, moved_tau(it, f, y, yp));
        return m;
    }

    // Triangle f's tau with item it's node at y (and its partner at yp), in its own corner order.
    double moved_tau(const Item& it, int f, const Vec2& y, const Vec2& yp) const {
        const auto& t = plan_.triangles[static_cast<std::size_t>(f)];
        Vec2 c[3];
        for (int i = 0; i < 3; ++i) {
            const int v = t[static_cast<std::size_t>(i)];
            c[i] = v == it.node ? y : v == it.partner ? yp : at(v);
        }
        return tau(c[0], c[1], c[2]);
    }

    // Whether value(n, y) > bar, and if so the value in \p out: the same verdict, but the first
    // triangle not above \p bar ends it (the one that ended the last call is tried first, so
    // most rejected trial points cost one triangle).
    bool beats(std::size_t n, const Vec2& y, double bar, double& out) {
        const Item& it = plan_.items[n];
        if (rib_limited_ && !rib_within(it, y)) return false;
        const Vec2 yp = y + offset_[n];
        const std::size_t count = it.faces.size();
        double m = 1.0;
        for (std::size_t j = 0; j < count; ++j) {
            const std::size_t i = (first_ + j) % count;
            const double q = moved_tau(it, it.faces[i], y, yp);
            if (!(q > bar)) {
                first_ = i;
                return false;
            }
            m = std::min(m, q);
        }
        out = m;
        return m > bar;  // value() caps at 1
    }

    // The closed boundary of the node's (ghost or mirrored) submesh.
    void assemble(std::size_t n) {
        const Item& it = plan_.items[n];
        ring_.clear();
        switch (it.kind) {
            case Kind::interior:
                for (int v : it.ring) ring_.push_back(at(v));
                break;
            case Kind::periodic:
                for (std::size_t i = 0; i < it.ring.size(); ++i)
                    ring_.push_back(i < it.split ? at(it.ring[i]) : Vec2(at(it.ring[i]) - offset_[n]));
                break;
            case Kind::slide: {
                for (int v : it.ring) ring_.push_back(at(v));
                const Vec2 c = at(it.ring.front()), d = dir_[n];
                for (std::size_t i = it.ring.size() - 2; i >= 1; --i) {
                    const Vec2 p = at(it.ring[i]);
                    const Vec2 foot = c + d * d.dot(p - c);
                    ring_.push_back(2.0 * foot - p);  // mirrored across the line
                }
                break;
            }
        }
    }

    // The interval of s where x + s d keeps the real triangles of a sliding node positive.
    std::pair<double, double> line_kernel(std::size_t n, const Vec2& x) const {
        const Item& it = plan_.items[n];
        const Vec2 d = dir_[n];
        double lo = -1e300, hi = 1e300;
        for (std::size_t i = 0; i + 1 < it.ring.size(); ++i) {
            const Vec2 p = at(it.ring[i]), e = at(it.ring[i + 1]) - p;
            const double c0 = cross(e, x - p), c1 = cross(e, d);
            if (c1 > 0.0)
                lo = std::max(lo, -c0 / c1);
            else if (c1 < 0.0)
                hi = std::min(hi, -c0 / c1);
            else if (c0 <= 0.0)
                return {1.0, 0.0};
        }
        return {lo, hi};
    }

    // The rib's turns (deg) at a periodic item's node (at y), at its rib neighbour a and at b
    // (0 where that neighbour ends the rib).
    void rib_turns(const Item& it, const Vec2& y, double turn[3]) const {
        const auto [a, b, a2, b2] = it.rib;
        turn[0] = turning_deg(at(a), y, at(b));
        turn[1] = a2 >= 0 ? turning_deg(at(a2), at(a), y) : 0.0;
        turn[2] = b2 >= 0 ? turning_deg(y, at(b), at(b2)) : 0.0;
    }

    // Whether the rib's turns with the visited periodic item's node at y are within their caps.
    bool rib_within(const Item& it, const Vec2& y) const {
        double turn[3];
        rib_turns(it, y, turn);
        return turn[0] <= rib_cap_[0] && turn[1] <= rib_cap_[1] && turn[2] <= rib_cap_[2];
    }

    // One node (or pair): returns its move relative to the submesh breadth (0 if it stays).
    double visit(std::size_t n, SmoothReport& rep) {
        const Item& it = plan_.items[n];
        assemble(n);
        const Vec2 x = at(it.node);
        // A periodic pair may not turn its rib beyond the limit, nor beyond its turns now.
        rib_limited_ = it.kind == Kind::periodic && o_.tuning.rib_turn > 0.0;
        if (rib_limited_) {
            rib_turns(it, x, rib_cap_);
            for (double& c : rib_cap_) c = std::max(c, o_.tuning.rib_turn);
        }
        const double now = value(n, x);
        const double breadth = submesh_breadth(ring_);
        Vec2 best = x;
        double best_tau = now;
        first_ = 0;
        auto consider = [&](const Vec2& y) {
            double t = 0.0;
            if (beats(n, y, best_tau, t)) {
                best_tau = t;
                best = y;
                return true;
            }
            return false;
        };
        const bool slides = it.kind == Kind::slide;
        const Vec2 d = dir_[n];
        // A node whose triangles are all positive (interior or periodic: its submesh, ghost
        // included, is those triangles) and whose ring winds around it once has a simple,
        // star-shaped ring: convex or star, the same branch, without the pairwise tests.
        const BoundaryType type =
            !slides && now > 0.0 && winds_once(ring_, x) ? BoundaryType::star : classify_boundary(ring_);
        if (type == BoundaryType::convex || type == BoundaryType::star) {
            if (slides) {
                const auto [lo, hi] = line_kernel(n, x);
                kernel(ring_, kernel_, kernel_scratch_);
                if (!(lo < hi) || kernel_.empty()) {
                    ++rep.empty_kernels;
                    rep.empty_kernel_nodes.push_back(it.node);
                } else {
                    // Centroid of the mirrored submesh's kernel (on the line by symmetry; the
                    // projection removes rounding), kept within the valid segment.
                    const double sc = std::clamp((kernel_centroid(kernel_) - x).dot(d), lo, hi);
                    consider(x + sc * d);
                    const double s0 = (best - x).dot(d);
                    const double g = dual_cell_gradient(best, ring_).dot(d);
                    if (g != 0.0 && s0 >= lo && s0 <= hi) {
                        const double sign = g > 0.0 ? 1.0 : -1.0;
                        double step = 0.1 * (sign > 0.0 ? hi - s0 : s0 - lo);
                        const Vec2 from = best;
                        for (int t = 0; t < o_.tuning.trials && step > 0.0; ++t, step *= 0.5)
                            if (consider(from + sign * step * d)) break;
                    }
                }
            } else {
                kernel(ring_, kernel_, kernel_scratch_);
                if (kernel_.empty()) {
                    ++rep.empty_kernels;
                    rep.empty_kernel_nodes.push_back(it.node);
                } else {
                    consider(kernel_centroid(kernel_));  // centroid smoothing
                    const Vec2 g = dual_cell_gradient(best, ring_);
                    if (g.squaredNorm() > 0.0 && in_kernel(kernel_, best)) {
                        const Vec2 u = g.normalized();
                        double step = 0.1 * distance_to_exit(kernel_, best, u);
                        const Vec2 from = best;
                        for (int t = 0; t < o_.tuning.trials && step > 0.0; ++t, step *= 0.5)
                            if (consider(from + step * u)) break;
                    }
                }
            }
        } else {
            CellGradients g = perturbation_gradients(x, ring_);
            if (slides)
                for (Vec2& gj : g.gradient) gj = d * d.dot(gj);  // the node moves along its line only
            const Vec2 G = g.gradient[static_cast<std::size_t>(g.worst)];
            double gamma = untangling_step(g, 1e-3 * breadth, 0.1 * breadth);
            // tau does not see scale, so a tangled submesh can "improve" by sending its node far
            // away, sweep after sweep (found at 1e42 on a random blade's tip layer): the node
            // stays within its ring's bounding box grown by half the ring's breadth.
            Vec2 lo = ring_.empty() ? x : ring_.front(), hi = lo;
            for (const Vec2& p : ring_) {
                lo = lo.cwiseMin(p);
                hi = hi.cwiseMax(p);
            }
            const Vec2 margin = Vec2::Constant(0.5 * breadth);
            lo -= margin;
            hi += margin;
            auto inside = [&](const Vec2& y) {
                return (y.array() >= lo.array()).all() && (y.array() <= hi.array()).all();
            };
            for (int t = 0; t < o_.tuning.trials && gamma > 0.0; ++t, gamma *= 0.5)
                if (inside(x + gamma * G) && consider(x + gamma * G)) break;
        }
        if (!(best_tau > now)) return 0.0;
        x_[static_cast<std::size_t>(it.node)] = best;
        if (it.kind == Kind::periodic) {
            x_[static_cast<std::size_t>(it.partner)] = best + offset_[n];
            ++rep.periodic_moves;
        }
        if (slides) ++rep.slide_moves;
        ++rep.moves;
        return (best - x).norm() / std::max(breadth, 1e-300);
    }

    const Plan& plan_;
    std::vector<Vec2>& x_;
    const SmoothOptions& o_;
    std::vector<Vec2> offset_, dir_;
    std::vector<char> usable_;
    bool rib_limited_ = false;  // the item visited is a periodic pair under the rib's turn limit
    double rib_cap_[3] = {};    // ... and the turns it may reach (rib_turns' order)
    std::vector<Vec2> ring_, kernel_, kernel_scratch_;
    std::vector<char> dirty_;       // per item: something it reads moved since its last visit
    std::vector<char> last_empty_;  // per item: its last visit found an empty kernel
    std::vector<double> tau_;       // per triangle of the plan: its tau now
    std::size_t first_ = 0;         // beats(): where the last rejection was
};

void check_options(const SmoothOptions& o) { validate(o); }

Plan stack_plan(const LayerStack& st, const SmoothOptions& o) {
    const TriMesh& m = st.mesh();
    std::vector<std::array<int, 3>> tri;
    tri.reserve(m.n_faces());
    for (const auto f : m.faces()) {
        std::array<int, 3> t{};
        int i = 0;
        for (const auto v : m.fv_range(f)) t[static_cast<std::size_t>(i++)] = v.idx();
        tri.push_back(t);
    }
    std::vector<VertexRole> role;
    std::vector<int> partner;
    for (const auto v : m.vertices()) {
        role.push_back(st.role(v));
        partner.push_back(st.partner(v));
    }
    return make_plan(std::move(tri), role, partner, o);
}

SmoothReport run_layer(LayerStack& st, int k, const Plan& plan, const SmoothOptions& o,
                       std::vector<char>* idle = nullptr, std::vector<char>* empty = nullptr) {
    auto& xy = st.coordinates(k);
    std::vector<Vec2> x;
    x.reserve(xy.size());
    for (const auto& p : xy) x.emplace_back(p[0], p[1]);
    SmoothReport rep = LayerSmoother(plan, x, o).run(idle, empty);
    for (std::size_t i = 0; i < x.size(); ++i) xy[i] = OpenMesh::Vec2d(x[i].x(), x[i].y());
    rep.layer = k;
    rep.smoothed = true;
    return rep;
}

}  // namespace

SmoothReport smooth_layer(LayerStack& st, int k, const SmoothOptions& o) {
    check_options(o);
    if (k < 0 || k >= st.layer_count()) throw InvalidInputError("layer " + std::to_string(k) + " does not exist");
    if (!st.layer(k).interior_set)
        throw InvalidInputError("layer " + std::to_string(k) + "'s interior nodes are unset");
    return run_layer(st, k, stack_plan(st, o), o);
}

void SmoothMemory::forget_layer(int k) {
    if (k >= 0 && static_cast<std::size_t>(k) < idle_.size())
        std::fill(idle_[static_cast<std::size_t>(k)].begin(), idle_[static_cast<std::size_t>(k)].end(), 0);
}

void SmoothMemory::forget(int v) {
    for (std::size_t k = 0; k < idle_.size(); ++k)
        if (v >= 0 && static_cast<std::size_t>(v) < idle_[k].size()) idle_[k][static_cast<std::size_t>(v)] = 0;
}

std::vector<SmoothReport> smooth_layers(LayerStack& st, const SmoothOptions& o, SmoothMemory* memory) {
    check_options(o);
    const int L = st.layer_count();
    const std::vector<char> chosen = detail::chosen_layers(st, o.layers);
    const Plan plan = stack_plan(st, o);
    if (memory) {
        // Sized to the stack's vertices (unknown ones are not idle).
        const std::size_t n = st.mesh().n_vertices();
        memory->idle_.resize(static_cast<std::size_t>(L));
        memory->empty_.resize(static_cast<std::size_t>(L));
        for (int k = 0; k < L; ++k) {
            memory->idle_[static_cast<std::size_t>(k)].resize(n, 0);
            memory->empty_[static_cast<std::size_t>(k)].resize(n, 0);
        }
    }
    std::vector<SmoothReport> reps(static_cast<std::size_t>(L));
    detail::parallel_for(L, o.threads, [&](int k) {
        if (chosen[static_cast<std::size_t>(k)]) {
            const auto j = static_cast<std::size_t>(k);
            reps[j] =
                memory ? run_layer(st, k, plan, o, &memory->idle_[j], &memory->empty_[j]) : run_layer(st, k, plan, o);
        } else {
            reps[static_cast<std::size_t>(k)].layer = k;
        }
    });
    return reps;
}

std::vector<SmoothReport> smooth_layers_outward(LayerStack& st, const SmoothOptions& o) {
    check_options(o);
    const int L = st.layer_count();
    const std::vector<char> chosen = detail::chosen_layers(st, o.layers);
    const Plan plan = stack_plan(st, o);
    const TriMesh& m = st.mesh();
    const std::size_t n = m.n_vertices();
    // The vertices that take the displacement: those smoothing may move freely (the plan's
    // interior items, within options.nodes) and the lower end of a periodic pair (its upper end
    // placed at the pair's own mapped offset); sliding and fixed ones stay.
    std::vector<char> moves(n, 0);
    std::vector<int> upper(n, -1);
    for (const Item& it : plan.items) {
        if (it.kind == Kind::slide) continue;
        moves[static_cast<std::size_t>(it.node)] = 1;
        if (it.kind == Kind::periodic) upper[static_cast<std::size_t>(it.node)] = it.partner;
    }
    auto min_tau = [&](const std::vector<OpenMesh::Vec2d>& x) {
        double t = 1.0;
        for (const auto& f : plan.triangles) t = std::min(t, tau(x, f));
        return t;
    };
    std::vector<SmoothReport> reps(static_cast<std::size_t>(L));
    for (int k = 0; k < L; ++k) reps[static_cast<std::size_t>(k)].layer = k;
    using Shift = std::vector<OpenMesh::Vec2d>;
    // Smooths layer k from its points moved by all, half or none of the mean of \p from (the
    // largest min tau wins; none on a tie); returns what that start and smoothing moved its
    // nodes by.
    auto smooth = [&](int k, const std::vector<const Shift*>& from) {
        auto& x = st.coordinates(k);
        const Shift mapped = x;
        if (!from.empty()) {
            const double w = 1.0 / static_cast<double>(from.size());
            Shift d(n, OpenMesh::Vec2d(0.0, 0.0));
            for (const Shift* f : from)
                for (std::size_t i = 0; i < n; ++i) d[i] += w * (*f)[i];
            double best = min_tau(mapped);
            Shift y;
            for (double part : {1.0, 0.5}) {
                y = mapped;
                for (std::size_t i = 0; i < n; ++i) {
                    if (!moves[i]) continue;
                    y[i] = mapped[i] + part * d[i];
                    if (upper[i] >= 0) {
                        const auto w = static_cast<std::size_t>(upper[i]);
                        y[w] = y[i] + (mapped[w] - mapped[i]);
                    }
                }
                const double t = min_tau(y);
                if (t > best) {
                    best = t;
                    x = y;
                }
            }
        }
        reps[static_cast<std::size_t>(k)] = run_layer(st, k, plan, o);
        Shift out(n, OpenMesh::Vec2d(0.0, 0.0));
        for (std::size_t i = 0; i < n; ++i)
            if (moves[i]) out[i] = x[i] - mapped[i];
        return out;
    };
    // The layers an even number of layers from the source ("anchors") go in two chains
    // outward, each from the anchor two layers nearer the source (the source layer from its own
    // points); every other layer goes from the mean of its two neighbours' displacements (or
    // the one it has) once they are done. Each layer's start depends on those layers only, so
    // the result does not depend on the order; two threads take whatever layer is ready
    // (anchors first), so neither waits long for the other's chain.
    if (L == 0) return reps;
    const int src = std::clamp(st.source_layer, 0, L - 1);
    auto is_chosen = [&](int k) { return k >= 0 && k < L && chosen[static_cast<std::size_t>(k)]; };
    auto anchor = [&](int k) { return (k - src) % 2 == 0; };
    // What each layer's start waits for: the layers whose displacement it takes.
    std::vector<std::vector<int>> needs(static_cast<std::size_t>(L));
    for (int k = 0; k < L; ++k) {
        if (!is_chosen(k) || k == src) continue;
        auto& w = needs[static_cast<std::size_t>(k)];
        if (anchor(k)) {
            // The nearest chosen anchor toward the source.
            const int step = k > src ? -2 : 2;
            for (int j = k + step; j >= 0 && j < L && (k > src ? j >= src : j <= src); j += step)
                if (is_chosen(j)) {
                    w.push_back(j);
                    break;
                }
        } else {
            for (int j : {k - 1, k + 1})
                if (is_chosen(j)) w.push_back(j);
        }
    }
    std::vector<Shift> shift(static_cast<std::size_t>(L));
    std::vector<char> done(static_cast<std::size_t>(L), 0), taken(static_cast<std::size_t>(L), 0);
    int left = 0;
    for (int k = 0; k < L; ++k) left += is_chosen(k);
    std::mutex lock;
    std::condition_variable ready;
    std::exception_ptr failure;
    auto next = [&]() {  // under the lock: a chosen layer not taken whose inputs are done, anchors first; -1: none
        int best = -1;
        for (int k = 0; k < L; ++k) {
            const auto j = static_cast<std::size_t>(k);
            if (!is_chosen(k) || taken[j]) continue;
            bool ok = true;
            for (int w : needs[j]) ok = ok && done[static_cast<std::size_t>(w)];
            if (!ok) continue;
            if (best < 0 || (anchor(k) && !anchor(best))) best = k;
        }
        return best;
    };
    detail::parallel_for(2, o.threads, [&](int) {  // two workers at most
        for (;;) {
            int k = -1;
            {
                std::unique_lock<std::mutex> g(lock);
                ready.wait(g, [&] { return left == 0 || failure || (k = next()) >= 0; });
                if (left == 0 || failure) return;
                taken[static_cast<std::size_t>(k)] = 1;
            }
            try {  // whatever throws ends every worker (none waits for this layer then)
                std::vector<const Shift*> from;
                for (int j : needs[static_cast<std::size_t>(k)]) from.push_back(&shift[static_cast<std::size_t>(j)]);
                Shift out = smooth(k, from);
                std::lock_guard<std::mutex> g(lock);
                if (anchor(k)) shift[static_cast<std::size_t>(k)] = std::move(out);
                done[static_cast<std::size_t>(k)] = 1;
                --left;
            } catch (...) {
                std::lock_guard<std::mutex> g(lock);
                if (!failure) failure = std::current_exception();
            }
            ready.notify_all();
        }
    });
    if (failure) std::rethrow_exception(failure);
    return reps;
}

struct NodeSmoother::Impl {
    SmoothOptions options;
    Plan plan;                // in local vertex numbers
    std::vector<int> global;  // local vertex number -> the stack's (ascending)
};

NodeSmoother::NodeSmoother(const LayerStack& st, const SmoothOptions& o) : impl_(std::make_unique<Impl>()) {
    check_options(o);
    if (o.nodes.empty()) throw InvalidInputError("smoothing: no nodes to smooth");
    const TriMesh& m = st.mesh();
    const auto n = m.n_vertices();
    // The triangles around the nodes and their partners, in the mesh's face order: every
    // triangle a move reads, in the order the whole-stack plan holds them, so the items are
    // the same.
    std::vector<int> faces;
    auto take = [&](int v) {
        if (v < 0 || static_cast<std::size_t>(v) >= n) return;
        for (const auto f : m.vf_range(OpenMesh::VertexHandle(v))) faces.push_back(f.idx());
    };
    for (int v : o.nodes) {
        take(v);
        if (v < 0 || static_cast<std::size_t>(v) >= n) continue;
        const int p = st.partner(OpenMesh::VertexHandle(v));
        take(p);
        // A periodic pair's rib neighbours too: their fans give the rib's next nodes, whose
        // turns the pair's move changes.
        const int lower = st.role(OpenMesh::VertexHandle(v)) == VertexRole::periodic_lower ? v : p;
        if (lower < 0 || static_cast<std::size_t>(lower) >= n ||
            st.role(OpenMesh::VertexHandle(lower)) != VertexRole::periodic_lower)
            continue;
        for (const auto h : m.voh_range(OpenMesh::VertexHandle(lower)))
            if (m.is_boundary(m.edge_handle(h))) take(m.to_vertex_handle(h).idx());
    }
    std::sort(faces.begin(), faces.end());
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    // Their vertices, numbered locally in the stack's order (so the items come in the same
    // order as in a whole-stack plan, and a run copies these points only).
    std::vector<std::array<int, 3>> tri;
    tri.reserve(faces.size());
    auto& global = impl_->global;
    for (int f : faces) {
        std::array<int, 3> t{};
        int i = 0;
        for (const auto v : m.fv_range(OpenMesh::FaceHandle(f))) {
            t[static_cast<std::size_t>(i++)] = v.idx();
            global.push_back(v.idx());
        }
        tri.push_back(t);
    }
    std::sort(global.begin(), global.end());
    global.erase(std::unique(global.begin(), global.end()), global.end());
    auto local = [&](int v) {
        const auto at = std::lower_bound(global.begin(), global.end(), v);
        return at != global.end() && *at == v ? static_cast<int>(at - global.begin()) : -1;
    };
    for (auto& t : tri)
        for (int& v : t) v = local(v);
    // A partner outside the triangles is never one a move needs (-1 decides alike).
    std::vector<VertexRole> role;
    std::vector<int> partner;
    role.reserve(global.size());
    partner.reserve(global.size());
    for (int v : global) {
        role.push_back(st.role(OpenMesh::VertexHandle(v)));
        const int p = st.partner(OpenMesh::VertexHandle(v));
        partner.push_back(p < 0 ? -1 : local(p));
    }
    impl_->options = o;
    impl_->options.nodes.clear();
    for (int v : o.nodes) {
        const int l = v >= 0 && static_cast<std::size_t>(v) < n ? local(v) : -1;
        if (l >= 0) impl_->options.nodes.push_back(l);
    }
    if (impl_->options.nodes.empty()) impl_->options.nodes.push_back(-1);  // nothing to move, and not "every node"
    impl_->plan = make_plan(std::move(tri), role, partner, impl_->options);
}

NodeSmoother::~NodeSmoother() = default;

SmoothReport NodeSmoother::run(LayerStack& st, int k) const {
    if (k < 0 || k >= st.layer_count()) throw InvalidInputError("layer " + std::to_string(k) + " does not exist");
    if (!st.layer(k).interior_set)
        throw InvalidInputError("layer " + std::to_string(k) + "'s interior nodes are unset");
    const auto& global = impl_->global;
    auto& xy = st.coordinates(k);
    std::vector<Vec2> x;
    x.reserve(global.size());
    for (int v : global) x.emplace_back(xy[static_cast<std::size_t>(v)][0], xy[static_cast<std::size_t>(v)][1]);
    SmoothReport rep = LayerSmoother(impl_->plan, x, impl_->options).run();
    for (std::size_t i = 0; i < x.size(); ++i)
        xy[static_cast<std::size_t>(global[i])] = OpenMesh::Vec2d(x[i].x(), x[i].y());
    for (int& v : rep.empty_kernel_nodes) v = global[static_cast<std::size_t>(v)];
    rep.layer = k;
    rep.smoothed = true;
    return rep;
}

void check_planar_mesh(const PlanarMesh& mesh) {
    const std::size_t n = mesh.points.size();
    for (std::size_t v = 0; v < n; ++v)
        if (!std::isfinite(mesh.points[v].x()) || !std::isfinite(mesh.points[v].y()))
            throw InvalidInputError("vertex " + std::to_string(v) + " has a non-finite coordinate");
    std::map<std::pair<int, int>, std::size_t> directed;
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
        const auto& t = mesh.triangles[f];
        for (int c : t)
            if (c < 0 || static_cast<std::size_t>(c) >= n)
                throw InvalidInputError("face " + std::to_string(f) + ": vertex index " + std::to_string(c) +
                                        " out of range (" + std::to_string(n) + " vertices)");
        if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0])
            throw InvalidInputError("face " + std::to_string(f) + " repeats a vertex");
        for (int i = 0; i < 3; ++i) {
            const std::pair<int, int> e{t[static_cast<std::size_t>(i)], t[static_cast<std::size_t>((i + 1) % 3)]};
            const auto [where, fresh] = directed.emplace(e, f);
            if (!fresh)
                throw InvalidInputError("face " + std::to_string(f) + ": edge " + std::to_string(e.first) + "-" +
                                        std::to_string(e.second) + " is also in face " + std::to_string(where->second) +
                                        " in the same direction (a non-manifold edge or inconsistent orientation)");
        }
    }
    const FarEdges far = far_edges(n, mesh.triangles);
    std::vector<int> chain;
    for (std::size_t v = 0; v < n; ++v) {
        bool closed = false;
        if (!far[v].empty() && !fan(far[v], chain, closed))
            throw InvalidInputError("vertex " + std::to_string(v) +
                                    " is not manifold: its triangles do not form one fan");
    }
}

SmoothReport smooth_planar(PlanarMesh& mesh, const SmoothOptions& o) {
    check_options(o);
    check_planar_mesh(mesh);
    double area = 0.0;
    for (const auto& t : mesh.triangles) {
        const Vec2 a = mesh.points[static_cast<std::size_t>(t[0])];
        area += cross(mesh.points[static_cast<std::size_t>(t[1])] - a, mesh.points[static_cast<std::size_t>(t[2])] - a);
    }
    const bool mirror = area < 0.0;  // a clockwise mesh is smoothed as its mirror image
    auto flip = [&] {
        for (Vec2& p : mesh.points) p.y() = -p.y();
    };
    if (mirror) flip();
    // Boundary nodes (on an edge of one triangle only) stay; so do nodes of no triangle.
    const std::size_t n = mesh.points.size();
    std::vector<VertexRole> role(n, VertexRole::interface);
    const FarEdges far = far_edges(n, mesh.triangles);
    std::vector<int> chain;
    for (std::size_t v = 0; v < n; ++v) {
        bool closed = false;
        if (fan(far[v], chain, closed) && closed) role[v] = VertexRole::interior;
    }
    const Plan plan = make_plan(mesh.triangles, role, std::vector<int>(n, -1), o);
    SmoothReport rep = LayerSmoother(plan, mesh.points, o).run();
    if (mirror) flip();
    rep.smoothed = true;
    return rep;
}

}  // namespace turbo
