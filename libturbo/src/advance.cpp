#include "turbo/advance.h"

#include "turbo/error.h"
#include "turbo/improve.h"
#include "turbo/quality.h"
#include "turbo/smooth.h"

#include "parallel.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace turbo {

std::vector<int> control_layers(const LayerStack& st, double step) {
    if (!(step >= 0.0 && step <= 1.0)) throw InvalidInputError("the advancing step must lie in [0, 1]");
    const int L = st.layer_count(), src = st.source_layer;
    std::vector<int> out{src};
    if (step == 0.0) return out;
    for (int dir : {1, -1}) {
        int last = src;
        const int end = dir > 0 ? L - 1 : 0;
        while (last != end) {
            const double want = st.layer(last).span + dir * step;
            int best = last + dir;  // at least one layer on
            for (int k = last + dir; dir > 0 ? k <= end : k >= end; k += dir)
                if (std::abs(st.layer(k).span - want) < std::abs(st.layer(best).span - want)) best = k;
            out.push_back(best);
            last = best;
        }
    }
    return out;
}

namespace {

AdvanceReport advance_once(LayerStack& st, const AdvanceOptions& o) {
    const std::vector<int> controls = control_layers(st, o.step);
    const int L = st.layer_count(), src = st.source_layer;
    if (!st.layer(src).interior_set) throw InvalidInputError("the source layer's interior nodes are unset");
    AdvanceReport rep;
    rep.control_layers = controls;
    MapOptions mo;
    mo.method = o.method;
    mo.tuning.steps = o.tuning.map_steps;
    mo.threads = o.improve.smooth.threads;
    SmoothOptions so = o.improve.smooth;
    for (int k = 0; k < L; ++k)
        if (k != src) st.layer(k).interior_set = false;
    if (o.step > 0.0) {
        // What smoothing learned carries from step to step: the layers done before are not
        // visited again but around the swaps (the same result; see SmoothMemory).
        SmoothMemory memory;
        std::vector<int> done{src};
        for (std::size_t i = 1; i < controls.size(); ++i) {
            const int c = controls[i];
            // Its predecessor: the control layer next to it toward the source.
            int from = src;
            for (int d : done)
                if ((c > src && d < c && d > from) || (c < src && d > c && d < from)) from = d;
            mo.from_layer = from;
            mo.layers = {c};
            map_layers(st, mo);
            memory.forget_layer(c);
            so.layers = {c};
            smooth_layers(st, so, &memory);
            done.push_back(c);
            ImproveOptions io = o.improve;
            io.angles = false;
            io.relax = false;  // once, by the caller's smoothing and swapping of the whole stack
            io.swap.layers = done;
            const ImproveReport ir = smooth_and_swap(st, io, &memory);
            AdvanceStep s;
            s.layer = c;
            s.from = from;
            for (const auto& r : ir.rounds) {
                s.swaps += r.swaps;
                s.sweeps += r.sweeps;
            }
            s.rounds = static_cast<int>(ir.rounds.size());
            s.min_tau = ir.min_tau_after;
            rep.swaps += s.swaps;
            rep.steps.push_back(s);
            if (o.on_step) o.on_step(static_cast<int>(i), static_cast<int>(controls.size()) - 1);
        }
    }
    // Every other layer from its nearest control layer (by span; the lower index on a tie).
    std::vector<std::vector<int>> groups(static_cast<std::size_t>(L));
    for (int k = 0; k < L; ++k) {
        if (std::find(controls.begin(), controls.end(), k) != controls.end()) continue;
        int best = controls.front();
        for (int c : controls) {
            const double dc = std::abs(st.layer(c).span - st.layer(k).span);
            const double db = std::abs(st.layer(best).span - st.layer(k).span);
            if (dc < db || (dc == db && c < best)) best = c;
        }
        groups[static_cast<std::size_t>(best)].push_back(k);
    }
    std::vector<int> rest;
    for (int c = 0; c < L; ++c) {
        const auto& g = groups[static_cast<std::size_t>(c)];
        if (g.empty()) continue;
        mo.from_layer = c;
        mo.layers = g;
        map_layers(st, mo);
        rest.insert(rest.end(), g.begin(), g.end());
    }
    // With step 0 this smooths every layer, the source too (turbo-map | turbo-smooth); else
    // the layers just mapped (the control layers are smoothed already).
    std::sort(rest.begin(), rest.end());
    if (o.step == 0.0) {
        rep.mapped = overall_quality(st, o.improve.smooth.threads);
        rep.mapped_set = true;
    }
    so.layers = o.step > 0.0 ? rest : std::vector<int>{};
    if (o.step == 0.0 && o.tuning.warm_start)
        smooth_layers_outward(st, so);
    else if (o.step == 0.0 || !rest.empty())
        smooth_layers(st, so);
    const OverallQuality q = overall_quality(st, o.improve.smooth.threads);
    rep.min_tau = q.min_tau;
    rep.inverted = q.inverted;
    if (o.step == 0.0) rep.smoothed = q;
    return rep;
}

// Why mapping every layer from the source did not give a usable stack ("" if it did): a
// coordinate that is not finite, an inverted triangle after smoothing, or periodic pairs off.
std::string unusable(const LayerStack& st, const AdvanceReport& r, int threads) {
    for (int k = 0; k < st.layer_count(); ++k)
        for (const auto& p : st.coordinates(k))
            if (!std::isfinite(p[0]) || !std::isfinite(p[1]))
                return "layer " + std::to_string(k) + " has a coordinate that is not finite";
    if (r.inverted > 0) return std::to_string(r.inverted) + " triangles stayed inverted after smoothing";
    for (const auto& q : stack_quality(st, threads))
        if (q.set && !(q.periodic_error <= 1e-9 * st.period()))
            return "layer " + std::to_string(q.layer) + "'s periodic pairs are off by " +
                   std::to_string(q.periodic_error);
    return "";
}

// Why layer k is unusable ("" if it is not): a coordinate that is not finite, an inverted
// triangle, or periodic pairs off.
std::string layer_unusable(const LayerStack& st, int k) {
    for (const auto& p : st.coordinates(k))
        if (!std::isfinite(p[0]) || !std::isfinite(p[1])) return "a coordinate that is not finite";
    const TriMesh& m = st.mesh();
    const auto& xy = st.coordinates(k);
    int inverted = 0;
    for (const auto f : m.faces()) inverted += !(tau(xy, face_vertices(m, f)) > 0.0);
    if (inverted > 0) return std::to_string(inverted) + " inverted triangles";
    double error = 0.0;
    for (const auto v : m.vertices()) {
        const int p = st.partner(v);
        if (p < 0) continue;
        const auto& up = xy[static_cast<std::size_t>(v.idx())];
        const auto& lo = xy[static_cast<std::size_t>(p)];
        if (up[1] < lo[1]) continue;
        error = std::max({error, std::abs(up[0] - lo[0]), std::abs(up[1] - lo[1] - st.period())});
    }
    if (!(error <= 1e-9 * st.period())) return "periodic pairs off by " + std::to_string(error);
    return "";
}

// AdvanceOptions::tuning.repair: maps every unusable layer again from its neighbour toward the source,
// outward from the source, and smooths it; true if every layer is usable then (the repaired
// layers and what was wrong in \p r).
bool repair_layers(LayerStack& st, const AdvanceOptions& o, AdvanceReport& r) {
    const int L = st.layer_count(), src = st.source_layer;
    std::vector<std::string> why(static_cast<std::size_t>(L));
    detail::parallel_for(L, o.improve.smooth.threads,
                         [&](int k) { why[static_cast<std::size_t>(k)] = layer_unusable(st, k); });
    if (!why[static_cast<std::size_t>(src)].empty()) return false;
    MapOptions mo;
    mo.method = o.method;
    mo.tuning.steps = o.tuning.map_steps;
    mo.threads = o.improve.smooth.threads;
    SmoothOptions so = o.improve.smooth;
    for (const int dir : {1, -1})
        for (int k = src + dir; k >= 0 && k < L; k += dir) {
            if (why[static_cast<std::size_t>(k)].empty()) continue;
            if (r.repaired_why.empty())
                r.repaired_why = "layer " + std::to_string(k) + ": " + why[static_cast<std::size_t>(k)];
            mo.from_layer = k - dir;
            mo.layers = {k};
            try {
                map_layers(st, mo);
            } catch (const Error&) {
                return false;  // the layer cannot be mapped from there (or the stack not at all): fall back
            }
            so.layers = {k};
            smooth_layers(st, so);
            if (!layer_unusable(st, k).empty()) return false;
            r.repaired.push_back(k);
        }
    std::sort(r.repaired.begin(), r.repaired.end());
    const OverallQuality q = overall_quality(st, o.improve.smooth.threads);
    r.min_tau = q.min_tau;
    r.inverted = q.inverted;
    return true;
}

}  // namespace

AdvanceReport advance_layers(LayerStack& st, const AdvanceOptions& o) {
    validate(o);
    if (o.step > 0.0 || o.tuning.fallback_step == 0.0) return advance_once(st, o);
    const LayerStack source = st;
    AdvanceReport first = advance_once(st, o);
    const std::string why = unusable(st, first, o.improve.smooth.threads);
    if (why.empty()) return first;
    if (o.tuning.repair && repair_layers(st, o, first)) return first;
    first.repaired.clear();
    first.repaired_why.clear();
    // Mapped at once, the stack is unusable: advance from the source instead (the first two
    // rows of the paper's tables stay those of the mapping at once).
    st = source;
    AdvanceOptions again = o;
    again.step = o.tuning.fallback_step;
    AdvanceReport rep = advance_once(st, again);
    rep.mapped = first.mapped;
    rep.smoothed = first.smoothed;
    rep.mapped_set = true;
    rep.fell_back = why;
    return rep;
}

}  // namespace turbo
