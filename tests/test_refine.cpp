#include "turbo/error.h"
#include "turbo/improve.h"
#include "turbo/map.h"
#include "turbo/preset.h"
#include "turbo/quality.h"
#include "turbo/refine.h"
#include "turbo/size_field.h"
#include "turbo/smooth.h"
#include "turbo/source.h"

#include <gtest/gtest.h>

#include "rotor_stack.h"

#include <array>
#include <cmath>

using namespace turbo;

namespace {

using test::improved_rotor;

}  // namespace

// Inserted vertices are interior, unpaired and placed on every layer; counts follow (one
// vertex, two more faces per insertion); nothing inverts; pairs stay exact; the min tau does
// not drop; the boundary is untouched.
TEST(Refine, InsertedVerticesAreCompleteAndNothingInverts) {
    LayerStack st = improved_rotor(4);
    const LayerStack before = st;
    RefineOptions o;
    o.add = 24;
    o.tuning.step_fraction = 0.5;
    o.remove = false;  // insertion alone: vertex indices stay (RemovalKeepsTheBoundaryAndThePairs)
    o.improve.smooth.threads = 2;
    const RefineReport r = refine(st, o);
    EXPECT_EQ(r.removed, 0);
    ASSERT_FALSE(r.steps.empty());
    EXPECT_GT(r.inserted, 0);
    EXPECT_LE(r.inserted, 24);
    EXPECT_GE(r.min_tau_after, r.min_tau_before);
    EXPECT_EQ(r.inverted_after, 0);
    const TriMesh& m = st.mesh();
    EXPECT_EQ(m.n_vertices(), before.mesh().n_vertices() + static_cast<std::size_t>(r.inserted));
    EXPECT_EQ(m.n_faces(), before.mesh().n_faces() + 2 * static_cast<std::size_t>(r.inserted));
    for (const auto v : m.vertices()) {
        if (static_cast<std::size_t>(v.idx()) < before.mesh().n_vertices()) {
            EXPECT_EQ(st.role(v), before.role(v));
            EXPECT_EQ(st.partner(v), before.partner(v));
            if (st.role(v) == VertexRole::interface || st.role(v) == VertexRole::corner) {
                for (int k = 0; k < st.layer_count(); ++k) EXPECT_EQ(st.point(k, v), before.point(k, v));
            }
            continue;
        }
        EXPECT_EQ(st.role(v), VertexRole::interior);
        EXPECT_EQ(st.partner(v), -1);
        EXPECT_TRUE(m.is_manifold(v));
        for (int k = 0; k < st.layer_count(); ++k) {
            EXPECT_TRUE(std::isfinite(st.point(k, v).x()) && std::isfinite(st.point(k, v).y()));
        }
    }
    for (const auto& q : stack_quality(st)) {
        EXPECT_EQ(q.inverted, 0) << "layer " << q.layer;
        EXPECT_LE(q.periodic_error, 1e-12 * st.period());
        EXPECT_EQ(q.nodes, static_cast<int>(m.n_vertices()));
    }
    double prev = r.min_tau_before;
    for (const RefineStep& s : r.steps) {
        EXPECT_GE(s.min_tau, prev);  // every batch keeps or raises the min tau
        prev = s.min_tau;
    }
    // The changes' neighbourhoods were smoothed and swapped after the last batch, then polished.
    EXPECT_GE(r.settle_rounds, 1);
    EXPECT_TRUE(r.converged);
    EXPECT_LE(r.polish.outside_after, r.polish.outside_before);
}

// With removal (the default), boundary vertices are never removed: the roles' counts other
// than interior, the ring and corners stay where they were, every periodic vertex keeps a
// partner one pitch away (its partner's partner itself), counts follow, nothing inverts.
TEST(Refine, RemovalKeepsTheBoundaryAndThePairs) {
    LayerStack st = improved_rotor(4);
    const LayerStack before = st;
    RefineOptions o;
    o.add = 40;
    o.tuning.step_fraction = 0.5;
    o.improve.smooth.threads = 2;
    const RefineReport r = refine(st, o);
    EXPECT_GT(r.removed, 0);  // the case this test is for
    const TriMesh& m = st.mesh();
    EXPECT_EQ(m.n_vertices() + static_cast<std::size_t>(r.removed),
              before.mesh().n_vertices() + static_cast<std::size_t>(r.inserted));
    EXPECT_EQ(m.n_faces() + 2 * static_cast<std::size_t>(r.removed),
              before.mesh().n_faces() + 2 * static_cast<std::size_t>(r.inserted));
    EXPECT_GE(r.min_tau_after, r.min_tau_before);
    auto census = [](const LayerStack& s) {
        std::array<int, 7> n{};
        for (const auto v : s.mesh().vertices()) ++n[static_cast<std::size_t>(s.role(v))];
        return n;
    };
    const auto a = census(before), b = census(st);
    for (std::size_t i = 1; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << role_name(static_cast<VertexRole>(i));
    for (int i = 0; i < st.ni(); ++i)
        for (int k = 0; k < st.layer_count(); ++k)
            EXPECT_EQ(st.point(k, OpenMesh::VertexHandle(i)), before.point(k, OpenMesh::VertexHandle(i)));
    for (const auto v : m.vertices()) {
        EXPECT_TRUE(m.is_manifold(v));
        const VertexRole role = st.role(v);
        const bool paired =
            role == VertexRole::periodic_lower || role == VertexRole::periodic_upper || role == VertexRole::corner;
        if (!paired) {
            if (role != VertexRole::inlet && role != VertexRole::outlet) {
                EXPECT_EQ(st.partner(v), -1);
            }
            continue;
        }
        const int p = st.partner(v);
        ASSERT_GE(p, 0);
        ASSERT_LT(p, static_cast<int>(m.n_vertices()));
        EXPECT_EQ(st.partner(OpenMesh::VertexHandle(p)), v.idx());
        for (int k = 0; k < st.layer_count(); ++k) {
            const double dy = st.point(k, OpenMesh::VertexHandle(p)).y() - st.point(k, v).y();
            EXPECT_NEAR(std::abs(dy), st.period(), 1e-12 * st.period());
        }
    }
    for (const auto& q : stack_quality(st)) EXPECT_EQ(q.inverted, 0) << "layer " << q.layer;
    // Undone removals leave nothing marked deleted (OpenMesh's assign_connectivity keeps marks).
    int deleted = 0;
    for (const auto v : m.all_vertices()) deleted += m.status(v).deleted();
    for (const auto e : m.all_edges()) deleted += m.status(e).deleted();
    for (const auto f : m.all_faces()) deleted += m.status(f).deleted();
    EXPECT_EQ(deleted, 0);
    EXPECT_GT(r.steps.front().rejected, 0);
    // No kept change lowers the stack's min tau, not even across the passage (a periodic node
    // moves with its partner).
    double prev = r.min_tau_before;
    for (const auto& s : r.steps) {
        EXPECT_GE(s.min_tau, prev);
        prev = s.min_tau;
    }
}

TEST(Refine, RejectsUnsetLayersAndBadOptions) {
    SourceOptions so;
    so.layers = 3;
    LayerStack st = build_source(BladeSurface(generate_blade(preset("rotor88"))), so);
    EXPECT_THROW(refine(st), InvalidInputError);
    map_layers(st, MapOptions{});
    RefineOptions o;
    o.tuning.step_fraction = 0.0;
    EXPECT_THROW(refine(st, o), InvalidInputError);
    o = {};
    o.add = -1;
    EXPECT_THROW(refine(st, o), InvalidInputError);
    o.add = 0;
    o.size_tolerance = 0.5;
    EXPECT_THROW(refine(st, o), InvalidInputError);
    o.size_tolerance = 1.5;
    o.tuning.grading = 0.0;
    EXPECT_THROW(refine(st, o), InvalidInputError);
    o.tuning.grading = 0.8;
    o.tuning.size_drop = -0.1;
    EXPECT_THROW(refine(st, o), InvalidInputError);
    o.tuning.size_drop = 1.5;
    EXPECT_THROW(refine(st, o), InvalidInputError);
    o.tuning.size_drop = 0.05;
    const RefineReport r = refine(st, o);
    EXPECT_EQ(r.inserted, 0);
    EXPECT_TRUE(r.steps.empty());
}

// The length scale is each layer's own ring spacing at its ring nodes (and at their images one
// pitch up and down), and grows away from the ring no faster than the grading.
TEST(Refine, SizeFieldFollowsEveryLayersRing) {
    const LayerStack st = improved_rotor(3);
    const SizeField size(st, 0.8);
    const int ni = st.ni();
    for (int k = 0; k < st.layer_count(); ++k) {
        for (int i = 0; i < ni; ++i) {
            const Vec2 p = st.point(k, OpenMesh::VertexHandle(i));
            const Vec2 next = st.point(k, OpenMesh::VertexHandle((i + 1) % ni));
            const Vec2 prev = st.point(k, OpenMesh::VertexHandle((i + ni - 1) % ni));
            const double spacing = 0.5 * ((next - p).norm() + (p - prev).norm());
            EXPECT_LE(size.at(k, p), spacing + 1e-15);
            EXPECT_NEAR(size.at(k, p + Vec2(0.0, st.period())), size.at(k, p), 1e-15);
            const Vec2 away = p + Vec2(0.003, 0.004);  // 0.005 away
            EXPECT_LE(size.at(k, away), size.at(k, p) + 0.8 * 0.005 + 1e-15);
            EXPECT_GE(size.at(k, away), size.at(k, p) - 0.8 * 0.005 - 1e-15);
        }
    }
    // The tip's ring is shorter than the hub's: its length scale at the ring is finer.
    double hub = 0.0, tip = 0.0;
    for (int i = 0; i < ni; ++i) {
        hub += size.at(0, st.point(0, OpenMesh::VertexHandle(i)));
        tip += size.at(2, st.point(2, OpenMesh::VertexHandle(i)));
    }
    EXPECT_LT(tip, 0.8 * hub);
}

// --until-size: tubes too large for a tight length scale get vertices; fewer remain too large;
// the min tau does not fall and nothing inverts.
TEST(Refine, UntilSizeSplitsTheTubesTooLarge) {
    ImproveOptions io;
    io.relax = false;  // as turbo mesh's swapping before node insertion (relaxed, no tube is too large)
    LayerStack st = improved_rotor(3, io);
    RefineOptions o;
    o.until_size = true;
    o.size_tolerance = 1.0;
    o.tuning.step_fraction = 0.5;
    o.improve.smooth.threads = 2;
    const RefineReport r = refine(st, o);
    ASSERT_GT(r.oversize_before, 0);
    EXPECT_LT(r.oversize_after, r.oversize_before);
    int by_size = 0;
    for (const RefineStep& s : r.steps) by_size += s.by_size;
    EXPECT_GT(by_size, 0);
    EXPECT_GE(r.min_tau_after, r.min_tau_before);
    EXPECT_EQ(r.inverted_after, 0);
    for (const auto& q : stack_quality(st)) {
        EXPECT_EQ(q.inverted, 0) << "layer " << q.layer;
        EXPECT_LE(q.periodic_error, 1e-12 * st.period());
    }
}

// At the paper's resolution the first batches' removals and splits move periodic pairs: their
// partners' triangles across the passage must hold the batch's minimum too, so every batch
// keeps or raises the stack's min tau (it fell from 0.3349 to 0.2773 in the third batch when
// only the triangles on the change's side were checked).
TEST(Refine, BatchesNeverLowerTheMinTauAcrossThePassage) {
    LayerStack st = improved_rotor(51);
    RefineOptions o;
    o.add = 200;
    o.improve.smooth.threads = 2;
    o.improve.angles = false;  // the batches are the point, not the final polish
    const RefineReport r = refine(st, o);
    ASSERT_GE(r.steps.size(), 2u);
    double prev = r.min_tau_before;
    for (std::size_t i = 0; i < r.steps.size(); ++i) {
        EXPECT_GE(r.steps[i].min_tau, prev) << "batch " << i + 1;
        prev = r.steps[i].min_tau;
    }
}
