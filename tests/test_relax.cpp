// Global relaxation (relax_layers) and its place in smooth_and_swap.
#include "turbo/error.h"
#include "turbo/improve.h"
#include "turbo/map.h"
#include "turbo/preset.h"
#include "turbo/quality.h"
#include "turbo/relax.h"
#include "turbo/smooth.h"
#include "turbo/source.h"

#include <gtest/gtest.h>

#include "rotor_stack.h"

#include <algorithm>
#include <cmath>
#include <limits>

using namespace turbo;

namespace {

// rotor88 mapped, then smoothed and swapped node by node until that settles (no relaxation, no
// polish): the hub and tip layers keep stretched regions there.
LayerStack rotor_settled(int layers) {
    ImproveOptions io;
    io.angles = false;
    io.relax = false;
    return test::improved_rotor(layers, io);
}

double layer_min_tau(const LayerStack& st, int k) {
    double t = 1.0;
    for (const auto f : st.mesh().faces()) t = std::min(t, tau(st.coordinates(k), face_vertices(st.mesh(), f)));
    return t;
}

// Nothing inverted on any layer, periodic pairs one pitch apart to 1e-12.
void expect_valid(const LayerStack& st) {
    const double P = st.period();
    for (const auto& lq : stack_quality(st)) {
        EXPECT_EQ(lq.inverted, 0) << "layer " << lq.layer;
        EXPECT_LE(lq.periodic_error, 1e-12 * P) << "layer " << lq.layer;
    }
}

// One settled stack relaxed twice on two threads at \p iterations, without the second pass on
// the worst layers (so both runs stop at the same limit) and without the rib's turn limit (the
// numerics under test, not the ribs' barrier): with those options changed by \p first, then by
// \p second.
struct TwoRelaxations {
    LayerStack a, b;
    std::vector<RelaxReport> ra, rb;
};
template <class First, class Second>
TwoRelaxations relax_twice(const LayerStack& settled, int iterations, First first, Second second) {
    TwoRelaxations t{settled, settled, {}, {}};
    RelaxOptions o;
    o.threads = 2;
    o.iterations = iterations;
    o.tuning.again = 0.0;
    o.tuning.rib_turn = 0.0;
    RelaxOptions p = o;
    first(o);
    second(p);
    t.ra = relax_layers(t.a, o);
    t.rb = relax_layers(t.b, p);
    return t;
}

}  // namespace

// Where node-by-node smoothing has settled (another run moves nothing), relaxation raises the
// stack's min tau clearly; no layer's min tau falls, nothing inverts, the report's figures are
// the measured ones. O-grid and corner nodes stay bit for bit, periodic pairs stay one pitch
// apart to 1e-12, inlet and outlet nodes keep their m' exactly.
TEST(Relax, RaisesTheMinTauWhereNodeByNodeSmoothingIsStuck) {
    LayerStack st = rotor_settled(11);
    {
        LayerStack again = st;
        SmoothOptions so;
        so.threads = 2;
        smooth_layers(again, so);
        for (int k = 0; k < st.layer_count(); ++k)
            ASSERT_NEAR(layer_min_tau(again, k), layer_min_tau(st, k), 1e-6)
                << "node-by-node smoothing had not settled";
    }
    const LayerStack before = st;
    RelaxOptions o;
    o.threads = 2;
    const std::vector<RelaxReport> reps = relax_layers(st, o);
    ASSERT_EQ(reps.size(), 11u);
    double min_before = 1.0, min_after = 1.0;
    for (const RelaxReport& r : reps) {
        ASSERT_TRUE(r.relaxed) << "layer " << r.layer;
        EXPECT_GT(r.variables, 0);
        EXPECT_GT(r.iterations, 0);
        EXPECT_DOUBLE_EQ(r.min_tau_before, layer_min_tau(before, r.layer));
        EXPECT_DOUBLE_EQ(r.min_tau_after, layer_min_tau(st, r.layer));
        EXPECT_GE(r.min_tau_after, r.min_tau_before) << "layer " << r.layer;
        if (!r.kept) {
            EXPECT_EQ(st.coordinates(r.layer), before.coordinates(r.layer));
        }
        min_before = std::min(min_before, r.min_tau_before);
        min_after = std::min(min_after, r.min_tau_after);
    }
    EXPECT_GT(min_after, min_before + 0.05) << min_before << " -> " << min_after;
    const double P = st.period();
    const TriMesh& m = st.mesh();
    int moved = 0, slid = 0, pairs_moved = 0;
    for (int k = 0; k < st.layer_count(); ++k) {
        for (const auto v : m.vertices()) {
            const Vec2 p = st.point(k, v), p0 = before.point(k, v);
            moved += p != p0;
            switch (st.role(v)) {
                case VertexRole::interface:
                case VertexRole::corner:
                    EXPECT_EQ(p, p0) << "layer " << k << " vertex " << v.idx();
                    break;
                case VertexRole::periodic_lower: {
                    const Vec2 q = st.point(k, OpenMesh::VertexHandle(st.partner(v)));
                    EXPECT_NEAR(q.x() - p.x(), 0.0, 1e-12 * P) << "layer " << k << " vertex " << v.idx();
                    EXPECT_NEAR(q.y() - p.y(), P, 1e-12 * P) << "layer " << k << " vertex " << v.idx();
                    pairs_moved += p != p0;
                    break;
                }
                case VertexRole::inlet:
                case VertexRole::outlet:
                    EXPECT_EQ(p.x(), p0.x()) << "layer " << k << " vertex " << v.idx();  // on the line m' = const
                    slid += p != p0;
                    break;
                default:
                    break;
            }
        }
    }
    EXPECT_GT(moved, 0);
    EXPECT_GT(pairs_moved, 0);
    EXPECT_GT(slid, 0);
    expect_valid(st);
}

// The Laplacian preconditioner against plain L-BFGS from the same settled stack, at the same
// few iterations: it moves the stretched regions as a whole, so the stack's min tau ends
// clearly higher and every layer is kept; the node rules hold as above (ring and corners stay,
// pairs exact, nothing inverted).
TEST(Relax, ThePreconditionerGetsFurtherInTheSameIterations) {
    const LayerStack settled = rotor_settled(11);
    const TwoRelaxations t = relax_twice(
        settled, 20, [](RelaxOptions&) {}, [](RelaxOptions& o) { o.tuning.precondition = false; });
    const LayerStack& pc = t.a;
    const std::vector<RelaxReport>&rp = t.ra, &rq = t.rb;
    double min_pc = 1.0, min_plain = 1.0;
    for (int k = 0; k < settled.layer_count(); ++k) {
        const auto j = static_cast<std::size_t>(k);
        min_pc = std::min(min_pc, rp[j].min_tau_after);
        min_plain = std::min(min_plain, rq[j].min_tau_after);
        EXPECT_TRUE(rp[j].kept) << "layer " << k;
    }
    EXPECT_GT(min_pc, min_plain + 0.02) << min_plain << " -> " << min_pc;
    expect_valid(pc);
    for (const auto v : pc.mesh().vertices()) {
        if (pc.role(v) != VertexRole::interface && pc.role(v) != VertexRole::corner) continue;
        for (int k = 0; k < pc.layer_count(); ++k) EXPECT_EQ(pc.point(k, v), settled.point(k, v));
    }
}

// The preconditioner's factor with its small entries dropped (the default) against the exact
// factor, from the same settled stack at the same iterations: every layer still kept, the
// stack's min tau within 0.01 of the exact factor's, nothing inverted, pairs exact.
TEST(Relax, TheDroppedFactorRelaxesAsFarAsTheExactOne) {
    ASSERT_GT(RelaxOptions{}.tuning.drop, 0.0);
    const TwoRelaxations t = relax_twice(
        rotor_settled(11), 40, [](RelaxOptions&) {}, [](RelaxOptions& o) { o.tuning.drop = 0.0; });
    const LayerStack &dropped = t.a, &exact = t.b;
    const std::vector<RelaxReport>&rd = t.ra, &re = t.rb;
    double min_d = 1.0, min_e = 1.0, before = 1.0;
    for (int k = 0; k < dropped.layer_count(); ++k) {
        const auto j = static_cast<std::size_t>(k);
        EXPECT_TRUE(rd[j].kept) << "layer " << k;
        min_d = std::min(min_d, rd[j].min_tau_after);
        min_e = std::min(min_e, re[j].min_tau_after);
        before = std::min(before, rd[j].min_tau_before);
    }
    EXPECT_GT(min_d, before + 0.02) << before << " -> " << min_d;
    EXPECT_GT(min_d, min_e - 0.01) << "exact " << min_e << ", dropped " << min_d;
    bool differ = false;
    for (int k = 0; k < dropped.layer_count(); ++k) differ = differ || dropped.coordinates(k) != exact.coordinates(k);
    EXPECT_TRUE(differ) << "the drop made no difference";
    expect_valid(dropped);
}

// The second pass (RelaxOptions::tuning.again) against none, from the same settled stack: the first
// pass is the same (it runs after each chain), so a layer not relaxed again has the same points;
// the layers relaxed again are the worst of their chain among those at the iteration limit, at
// most the asked part of each chain; none falls in min tau, the stack's worst rises, nothing
// inverted, pairs exact.
TEST(Relax, TheWorstLayersAtTheLimitAreRelaxedAgain) {
    // Chains of 6 and 5 layers (source layer 5 starts the upper): 0.2 of them are 2 and 1 layers
    // (rounded up). At 40 iterations the middle layers stop before the limit.
    const int limit = 40;
    const LayerStack settled = rotor_settled(11);
    const TwoRelaxations t = relax_twice(
        settled, limit, [](RelaxOptions&) {}, [](RelaxOptions& o) { o.tuning.again = 0.2; });
    const LayerStack &once = t.a, &twice = t.b;
    const std::vector<RelaxReport>&r1 = t.ra, &r2 = t.rb;
    const int L = once.layer_count(), src = once.source_layer;
    ASSERT_EQ(L, 11);
    ASSERT_EQ(src, 5);
    int upper = 0, lower = 0, worst = -1;
    double min1 = 1.0, min2 = 1.0;
    for (int k = 0; k < L; ++k) {
        const auto j = static_cast<std::size_t>(k);
        ASSERT_TRUE(r1[j].kept) << "layer " << k;
        EXPECT_FALSE(r1[j].again);
        EXPECT_GE(r2[j].min_tau_after, r1[j].min_tau_after) << "layer " << k;
        if (r2[j].again) {
            EXPECT_EQ(r1[j].iterations, limit) << "layer " << k << " was not at the limit";
            EXPECT_GE(r2[j].iterations, r1[j].iterations) << "layer " << k;
            EXPECT_EQ(r2[j].min_tau_before, r1[j].min_tau_before) << "layer " << k;
            EXPECT_EQ(r2[j].inherited, r1[j].inherited) << "layer " << k;
            EXPECT_TRUE(r2[j].kept) << "layer " << k;
            ++(k >= src ? upper : lower);
        } else {
            EXPECT_EQ(twice.coordinates(k), once.coordinates(k)) << "layer " << k;
            EXPECT_EQ(r2[j].iterations, r1[j].iterations) << "layer " << k;
        }
        if (r1[j].min_tau_after < min1) {
            min1 = r1[j].min_tau_after;
            worst = k;
        }
        min2 = std::min(min2, r2[j].min_tau_after);
    }
    EXPECT_LE(upper, 2);
    EXPECT_LE(lower, 1);
    // In each chain, a layer at the limit not relaxed again is no worse than one that was.
    for (int k = 0; k < L; ++k)
        for (int q = 0; q < L; ++q) {
            const auto j = static_cast<std::size_t>(k), i = static_cast<std::size_t>(q);
            if ((k >= src) != (q >= src) || !r2[j].again || r2[i].again || r1[i].iterations < limit) continue;
            EXPECT_LE(r1[j].min_tau_after, r1[i].min_tau_after) << "layer " << k << " relaxed again before " << q;
        }
    ASSERT_GE(worst, 0);
    if (r1[static_cast<std::size_t>(worst)].iterations == limit) {
        EXPECT_TRUE(r2[static_cast<std::size_t>(worst)].again);
        EXPECT_GT(min2, min1) << "the worst layer " << worst << " did not rise";
    }
    EXPECT_GT(upper + lower, 0);
    expect_valid(twice);
    // All of each chain asked for: exactly the layers that reached the limit, and some did not.
    LayerStack all = settled;
    RelaxOptions o;
    o.threads = 2;
    o.iterations = limit;
    o.tuning.again = 1.0;
    o.tuning.rib_turn = 0.0;
    const std::vector<RelaxReport> r3 = relax_layers(all, o);
    int early = 0;
    for (int k = 0; k < L; ++k) {
        const auto j = static_cast<std::size_t>(k);
        EXPECT_EQ(r3[j].again, r1[j].iterations == limit) << "layer " << k;
        if (r1[j].iterations < limit) {
            ++early;
            EXPECT_EQ(all.coordinates(k), once.coordinates(k)) << "layer " << k;
        }
    }
    EXPECT_GT(early, 0) << "every layer reached the limit: the test shows nothing";
}

// The same positions for any thread count; the chosen layers only; --no-periodic and
// --no-slide keep those nodes.

TEST(Relax, SameResultForAnyThreadCountAndOnlyTheChosenLayers) {
    const LayerStack start = rotor_settled(7);
    LayerStack a = start, b = start, c = start, d = start;
    RelaxOptions o;
    o.iterations = 30;
    relax_layers(a, o);
    o.threads = 3;
    relax_layers(b, o);
    for (int k = 0; k < a.layer_count(); ++k) EXPECT_EQ(a.coordinates(k), b.coordinates(k)) << "layer " << k;
    // With help on any layer (help_from 0), layers 2 .. 6 only: the source layer 3 first, alone,
    // then chains of 3 layers (4 .. 6) and 1 (2), so the lower ends first and helps: the same.
    ASSERT_EQ(start.source_layer, 3);
    LayerStack one = start, helped = start;
    o.threads = 1;
    o.layers = {2, 3, 4, 5, 6};
    relax_layers(one, o);
    o.threads = 2;
    o.tuning.help_from = 0;
    relax_layers(helped, o);
    for (int k = 0; k < a.layer_count(); ++k) EXPECT_EQ(one.coordinates(k), helped.coordinates(k)) << "layer " << k;
    o.tuning.help_from = RelaxOptions{}.tuning.help_from;
    o.layers = {0, 6};
    relax_layers(c, o);
    for (int k = 0; k < c.layer_count(); ++k) {
        if (k == 0 || k == 6) {
            EXPECT_NE(c.coordinates(k), start.coordinates(k)) << "layer " << k;
        } else {
            EXPECT_EQ(c.coordinates(k), start.coordinates(k)) << "layer " << k;
        }
    }
    o.layers.clear();
    o.periodic = o.slide = false;
    relax_layers(d, o);
    for (int k = 0; k < d.layer_count(); ++k)
        for (const auto v : d.mesh().vertices())
            if (d.role(v) != VertexRole::interior) {
                EXPECT_EQ(d.point(k, v), start.point(k, v));
            }
}

// A layer with an inverted triangle is left alone (smoothing untangles; relaxation needs a
// valid start), the others are relaxed.
// The rib's barrier: relaxation turns no rib beyond the limit plus the slack (a node already
// beyond the limit: beyond its turn plus the slack); without the limit it lets them zigzag.
TEST(Relax, PeriodicRibsStayWithinTheirTurnLimit) {
    const LayerStack settled = rotor_settled(11);
    TwoRelaxations t = relax_twice(
        settled, 60, [](RelaxOptions& o) { o.tuning.rib_turn = RelaxOptions{}.tuning.rib_turn; },
        [](RelaxOptions& o) { o.tuning.rib_turn = 0.0; });
    const std::vector<LayerQuality> before = stack_quality(settled), limited = stack_quality(t.a),
                                    free = stack_quality(t.b);
    double most_free = 0.0;
    for (std::size_t k = 0; k < before.size(); ++k) {
        EXPECT_LE(limited[k].rib_turning, std::max(15.0, before[k].rib_turning) + RelaxOptions{}.tuning.rib_slack)
            << "layer " << k;
        most_free = std::max(most_free, free[k].rib_turning);
    }
    EXPECT_GT(most_free, 20.0);
    expect_valid(t.a);
}

TEST(Relax, LeavesAnInvertedLayerAlone) {
    LayerStack st = rotor_settled(5);
    // Move an interior node far across its neighbours on layer 2.
    OpenMesh::VertexHandle v;
    for (const auto u : st.mesh().vertices())
        if (st.role(u) == VertexRole::interior) {
            v = u;
            break;
        }
    ASSERT_TRUE(v.is_valid());
    const Vec2 far = st.point(2, OpenMesh::VertexHandle(0)) + Vec2(0.0, 0.5 * st.period());
    st.set_point(2, v, far);
    ASSERT_LE(layer_min_tau(st, 2), 0.0);
    const LayerStack before = st;
    const std::vector<RelaxReport> reps = relax_layers(st, RelaxOptions{});
    EXPECT_FALSE(reps[2].relaxed);
    EXPECT_FALSE(reps[2].kept);
    EXPECT_EQ(st.coordinates(2), before.coordinates(2));
    EXPECT_TRUE(reps[0].relaxed);
}

TEST(Relax, RejectsBadOptions) {
    LayerStack st = rotor_settled(3);
    auto bad = [&](auto change) {
        RelaxOptions o;
        change(o);
        EXPECT_THROW(relax_layers(st, o), InvalidInputError);
    };
    bad([](RelaxOptions& o) { o.tuning.power = 0; });
    bad([](RelaxOptions& o) { o.tuning.power = 65; });
    bad([](RelaxOptions& o) { o.iterations = -1; });
    bad([](RelaxOptions& o) { o.tolerance = std::numeric_limits<double>::quiet_NaN(); });
    bad([](RelaxOptions& o) { o.tuning.history = 0; });
    bad([](RelaxOptions& o) { o.tuning.drop = -1e-3; });
    bad([](RelaxOptions& o) { o.tuning.drop = 1.0; });
    bad([](RelaxOptions& o) { o.tuning.drop = std::numeric_limits<double>::quiet_NaN(); });
    bad([](RelaxOptions& o) { o.threads = 0; });
    bad([](RelaxOptions& o) { o.tuning.again = -0.1; });
    bad([](RelaxOptions& o) { o.tuning.again = 1.5; });
    bad([](RelaxOptions& o) { o.tuning.again = std::numeric_limits<double>::quiet_NaN(); });
    bad([](RelaxOptions& o) { o.layers = {3}; });
    bad([](RelaxOptions& o) { o.tuning.rib_turn = -1.0; });
    bad([](RelaxOptions& o) { o.tuning.rib_turn = 90.0; });
    bad([](RelaxOptions& o) { o.tuning.rib_turn = std::numeric_limits<double>::quiet_NaN(); });
    bad([](RelaxOptions& o) { o.tuning.rib_slack = -1.0; });
}

// smooth_and_swap with the relaxation (the default): the first round as without it, then the
// relaxation and a round of swapping alone (rounds_before_relax: more rounds before it); a
// higher min tau than without it, reported per layer. relax_first relaxes the mapped and
// smoothed layers before its rounds.
TEST(Relax, SmoothingAndSwappingRelaxAfterTheFirstRound) {
    SourceOptions so;
    so.layers = 7;
    LayerStack a = build_source(BladeSurface(generate_blade(preset("rotor88"))), so);
    map_layers(a, MapOptions{});
    LayerStack b = a, d = a;
    ImproveOptions io;
    io.smooth.threads = 2;
    io.angles = false;
    const ImproveReport with = smooth_and_swap(a, io);
    io.tuning.rounds_before_relax = 50;
    const ImproveReport settled = smooth_and_swap(d, io);
    io.relax = false;
    const ImproveReport without = smooth_and_swap(b, io);
    ASSERT_EQ(with.relaxation.size(), 7u);
    EXPECT_TRUE(without.relaxation.empty());
    ASSERT_GT(without.rounds.size(), 1u);
    ASSERT_EQ(with.rounds.size(), 2u);
    EXPECT_EQ(with.rounds[0].swaps, without.rounds[0].swaps);
    EXPECT_EQ(with.rounds[0].moves, without.rounds[0].moves);
    EXPECT_EQ(with.rounds[1].sweeps, 0);
    EXPECT_TRUE(with.converged);  // the swapping after the relaxation ran until nothing was left
    ASSERT_EQ(settled.rounds.size(), without.rounds.size() + 1);  // every round, then the swapping alone
    for (std::size_t r = 0; r < without.rounds.size(); ++r) EXPECT_EQ(settled.rounds[r].swaps, without.rounds[r].swaps);
    EXPECT_EQ(settled.rounds.back().sweeps, 0);
    EXPECT_GT(with.min_tau_after, without.min_tau_after + 0.02);
    EXPECT_GT(settled.min_tau_after, without.min_tau_after + 0.02);
    EXPECT_EQ(with.inverted_after, 0);
    EXPECT_EQ(settled.inverted_after, 0);
    LayerStack c = build_source(BladeSurface(generate_blade(preset("rotor88"))), so);
    map_layers(c, MapOptions{});
    smooth_layers(c, io.smooth);  // relaxation needs untangled layers
    io.relax = io.tuning.relax_first = true;
    const ImproveReport first = smooth_and_swap(c, io);
    EXPECT_EQ(first.relaxation.size(), 7u);
    EXPECT_GT(first.min_tau_after, without.min_tau_after);
    EXPECT_EQ(first.inverted_after, 0);
    io.tuning.relax_first = false;
    io.tuning.rounds_before_relax = 0;
    EXPECT_THROW(smooth_and_swap(c, io), InvalidInputError);
}

// A stack without layers: nothing to relax, no report.
TEST(Relax, AStackWithoutLayersIsNothingToDo) {
    const LayerStack st = rotor_settled(3);
    LayerStack empty(st.endwalls(), {}, st.ni(), st.nj());
    EXPECT_TRUE(relax_layers(empty, RelaxOptions{}).empty());
}
