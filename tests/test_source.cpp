#include "helpers.h"

#include "turbo/blade_io.h"
#include "turbo/error.h"
#include "turbo/preset.h"
#include "turbo/quality.h"
#include "turbo/source.h"
#include "turbo/stack_io.h"

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <algorithm>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

using namespace turbo;
using namespace turbo::test;

namespace {

// Checks every acceptance property of a freshly built stack.
void check_stack(const LayerStack& st, const SourceReport& rep, const std::string& what, int target_nodes) {
    const TriMesh& m = st.mesh();
    const int L = st.layer_count();
    const int src = st.source_layer;
    // Source triangles: positive tau, angles >= 20 deg.
    const auto q = stack_quality(st);
    EXPECT_EQ(q[static_cast<std::size_t>(src)].inverted, 0) << what;
    EXPECT_GT(q[static_cast<std::size_t>(src)].min_tau, 0.0) << what;
    EXPECT_GE(q[static_cast<std::size_t>(src)].min_angle, 20.0) << what;
    if (target_nodes > 0) {
        EXPECT_NEAR(rep.source_nodes, target_nodes, 0.05 * target_nodes) << what;
    }
    // O-grids valid on every layer, periodic pairs exact, ribs set, interiors unset elsewhere.
    std::map<VertexRole, int> roles;
    for (const auto v : m.vertices()) ++roles[st.role(v)];
    EXPECT_EQ(roles[VertexRole::interface], st.ni()) << what;
    EXPECT_EQ(roles[VertexRole::corner], 4) << what;
    EXPECT_EQ(roles[VertexRole::periodic_lower], roles[VertexRole::periodic_upper]) << what;
    EXPECT_GT(roles[VertexRole::inlet], 0) << what;
    EXPECT_GT(roles[VertexRole::outlet], 0) << what;
    for (int k = 0; k < L; ++k) {
        const auto& l = q[static_cast<std::size_t>(k)];
        EXPECT_EQ(l.ogrid.invalid_quads, 0) << what << " layer " << k;
        EXPECT_LE(l.periodic_error, 1e-12 * st.period()) << what << " layer " << k;
        EXPECT_EQ(st.layer(k).interior_set, k == src);
        const LayerSurface surf = st.surface(k);
        double m_in = 0, m_out = 0;
        bool first_in = true, first_out = true;
        for (const auto v : m.vertices()) {
            const Vec2 p = st.point(k, v);
            const VertexRole r = st.role(v);
            if (r == VertexRole::interior) {
                EXPECT_EQ(std::isfinite(p.x()), k == src);
                continue;
            }
            ASSERT_TRUE(std::isfinite(p.x()) && std::isfinite(p.y())) << what << " layer " << k;
            if (r == VertexRole::interface) {
                EXPECT_EQ(p, st.layer(k).ogrid.at(v.idx(), st.nj() - 1));
            }
            // Inlet nodes all on one line m' = const, outlet likewise.
            if (r == VertexRole::inlet) {
                if (first_in) m_in = p.x(), first_in = false;
                EXPECT_EQ(p.x(), m_in);
            }
            if (r == VertexRole::outlet) {
                if (first_out) m_out = p.x(), first_out = false;
                EXPECT_EQ(p.x(), m_out);
            }
        }
        (void)surf;
    }
    // Delaunay away from the constraints: every interior edge is locally Delaunay.
    const auto& xy = st.coordinates(src);
    auto P = [&](OpenMesh::VertexHandle v) {
        return Vec2(xy[static_cast<std::size_t>(v.idx())][0], xy[static_cast<std::size_t>(v.idx())][1]);
    };
    int checked = 0;
    for (const auto e : m.edges()) {
        if (m.is_boundary(e)) continue;
        const auto h = m.halfedge_handle(e, 0), o = m.halfedge_handle(e, 1);
        const Vec2 a = P(m.from_vertex_handle(h)), b = P(m.to_vertex_handle(h));
        const Vec2 c = P(m.to_vertex_handle(m.next_halfedge_handle(h)));
        const Vec2 d = P(m.to_vertex_handle(m.next_halfedge_handle(o)));
        // d must not lie strictly inside the circumcircle of (a, b, c) (ccw).
        Eigen::Matrix3d M;
        const Vec2 pa = a - d, pb = b - d, pc = c - d;
        M << pa.x(), pa.y(), pa.squaredNorm(), pb.x(), pb.y(), pb.squaredNorm(), pc.x(), pc.y(), pc.squaredNorm();
        const double scale = pa.squaredNorm() * pb.norm() * pc.norm() + 1e-300;
        EXPECT_LE(M.determinant() / scale, 1e-9) << what << ": edge " << e.idx() << " is not Delaunay";
        ++checked;
    }
    EXPECT_GT(checked, 100);
}

}  // namespace

TEST(Source, PresetsAtDefaults) {
    for (const std::string& name : preset_names()) {
        const BladeSurface blade(generate_blade(preset(name)));
        SourceReport rep;
        const LayerStack st = build_source(blade, SourceOptions{}, &rep);
        EXPECT_EQ(st.layer_count(), 51);
        check_stack(st, rep, name, 480);
    }
}

TEST(Source, Rotor88At101LayersWithAMidSpanSource) {
    const BladeSurface blade(generate_blade(preset("rotor88")));
    SourceOptions o;
    o.layers = 101;
    o.tuning.source_span = 0.5;
    SourceReport rep;
    const LayerStack st = build_source(blade, o, &rep);
    EXPECT_EQ(st.source_layer, 50);
    check_stack(st, rep, "rotor88 mid", 480);
}

TEST(Source, ManySourceNodesRefinementEnds) {
    // 4000 and 8000 source nodes used to hang in the refinement: a size below the O-grid ring's
    // spacing no triangle on the ring could meet, circumcentres beyond unsplittable ring edges,
    // and points refused for ever near the ribs. Now each ends (the last by keeping every
    // boundary segment whole), at the requested count.
    const BladeSurface blade(generate_blade(preset("rotor88")));
    for (int n : {4000, 8000}) {
        SourceOptions o;
        o.layers = 5;
        o.source_nodes = n;
        SourceReport rep;
        const LayerStack st = build_source(blade, o, &rep);
        check_stack(st, rep, "rotor88 with " + std::to_string(n) + " source nodes", n);
    }
}

TEST(Source, BladeGenImport) {
    const auto dir = temp_dir("source-bladegen");
    const BladeSurface blade(read_blade(write_bladegen(dir, generate_blade(preset("flared"))).string()));
    SourceReport rep;
    const LayerStack st = build_source(blade, SourceOptions{}, &rep);
    check_stack(st, rep, "flared via BladeGen", 480);
}

TEST(Source, Deterministic) {
    const BladeSurface blade(generate_blade(preset("rotor88")));
    std::ostringstream a, b;
    write_stack(a, build_source(blade, SourceOptions{}));
    write_stack(b, build_source(blade, SourceOptions{}));
    EXPECT_TRUE(a.str() == b.str());
}

// The room the O-grid leaves to the periodic ribs on each layer, against the source layer's:
// at rotor88's defaults 0.41 of it at the tip; with 14 rings instead of 10 less than a third
// there (the mesh then misses the angle targets), which a note says. A cascade's layers
// are all alike.
TEST(Source, LittleRoomToTheRibsIsNoted) {
    auto noted = [](const SourceReport& r) {
        return std::any_of(r.notes.begin(), r.notes.end(),
                           [](const std::string& n) { return n.find("the O-grid comes within") != std::string::npos; });
    };
    // The distance reported is positive and no more than the distance to the nearest node on
    // the ribs of its layer (they lie on the ribs).
    auto check_gap = [](const LayerStack& st, const SourceReport& r, const std::string& what) {
        ASSERT_GE(r.ogrid_squeeze_layer, 0) << what;
        ASSERT_GE(r.ogrid_squeeze_node, 0) << what;
        ASSERT_LT(r.ogrid_squeeze_node, st.ni()) << what;
        const OpenMesh::VertexHandle ring(r.ogrid_squeeze_node);
        EXPECT_EQ(st.role(ring), VertexRole::interface) << what;
        const Vec2 q = st.point(r.ogrid_squeeze_layer, ring);
        double nearest = std::numeric_limits<double>::infinity();
        int on_ribs = 0;
        for (const auto v : st.mesh().vertices()) {
            const VertexRole role = st.role(v);
            if (role != VertexRole::periodic_lower && role != VertexRole::periodic_upper && role != VertexRole::corner)
                continue;
            nearest = std::min(nearest, (st.point(r.ogrid_squeeze_layer, v) - q).norm());
            ++on_ribs;
        }
        EXPECT_GT(on_ribs, 20) << what;
        EXPECT_GT(r.ogrid_squeeze_gap, 0.0) << what;
        EXPECT_LE(r.ogrid_squeeze_gap, nearest * (1.0 + 1e-12)) << what;
    };
    // rotor88 on 6 layers with nj rings: noted or not, the part within (lo, hi), at the tip.
    const BladeSurface rotor(generate_blade(preset("rotor88")));
    auto rotor_case = [&](int nj, bool note, double lo, double hi) {
        SourceOptions o;
        o.layers = 6;
        o.ogrid.nj = nj;
        SourceReport r;
        const LayerStack st = build_source(rotor, o, &r);
        const std::string what = "rotor88, " + std::to_string(nj) + " rings";
        EXPECT_EQ(noted(r), note) << what;
        EXPECT_GT(r.ogrid_squeeze, lo) << what;
        EXPECT_LT(r.ogrid_squeeze, hi) << what;
        EXPECT_EQ(r.ogrid_squeeze_layer, 5) << what;
        check_gap(st, r, what);
        return r;
    };
    rotor_case(10, false, 1.0 / 3.0, 0.5);
    const SourceReport narrow = rotor_case(14, true, 0.2, 1.0 / 3.0);
    bool named = false;
    for (const auto& n : narrow.notes) named = named || n.find("on layer 5 (span 1)") != std::string::npos;
    EXPECT_TRUE(named);
    SourceReport alike;
    const LayerStack sc = build_source(BladeSurface(generate_blade(preset("cascade"))), SourceOptions{}, &alike);
    EXPECT_FALSE(noted(alike));
    EXPECT_GT(alike.ogrid_squeeze, 0.999999);  // alike to rounding
}

// The layers' O-grids and ribs are built in parallel: the same stack for any thread count, and
// a failure names the same (lowest) layer.
TEST(Source, ThreadsGiveTheSameStackAndTheSameFailure) {
    const BladeSurface blade(generate_blade(preset("rotor88")));
    SourceOptions o;
    o.layers = 11;
    std::string bytes[2];
    for (int t : {1, 2}) {
        o.threads = t;
        std::ostringstream os;
        write_stack(os, build_source(blade, o));
        bytes[t - 1] = os.str();
    }
    EXPECT_FALSE(bytes[0].empty());
    EXPECT_TRUE(bytes[0] == bytes[1]);
    o.ogrid.first_cell = 0.05;  // nine uniform rows of it are far too thick for the passage
    std::string why[2];
    for (int t : {1, 2}) {
        o.threads = t;
        try {
            build_source(blade, o);
        } catch (const MeshingError& e) {
            why[t - 1] = e.what();
        }
    }
    EXPECT_NE(why[0].find("layer 0 "), std::string::npos) << why[0];
    EXPECT_EQ(why[0], why[1]);
}

// On large layers interior nodes (and triangles) come along a Hilbert curve: the two ends of an
// edge between interior nodes are near in the vertex numbering too. In the triangulator's
// refinement order they were a third of the count apart on average.
TEST(Source, NeighboursAreNearInTheNumbering) {
    const BladeSurface blade(generate_blade(preset("rotor88")));
    SourceOptions o;
    o.layers = 5;
    o.source_nodes = 6000;
    const LayerStack st = build_source(blade, o);
    const TriMesh& m = st.mesh();
    int interior = 0;
    for (const auto v : m.vertices()) interior += st.role(v) == VertexRole::interior;
    ASSERT_GT(interior, 5000);
    double gap = 0.0;
    int edges = 0;
    for (const auto e : m.edges()) {
        const auto h = m.halfedge_handle(e, 0);
        const auto a = m.from_vertex_handle(h), b = m.to_vertex_handle(h);
        if (st.role(a) != VertexRole::interior || st.role(b) != VertexRole::interior) continue;
        gap += std::abs(a.idx() - b.idx());
        ++edges;
    }
    EXPECT_LT(gap / edges, 0.02 * interior) << "mean gap " << gap / edges << " of " << interior;
    // Faces follow the curve too: consecutive faces of interior nodes only lie near each other
    // in the vertex numbering.
    double face_gap = 0.0;
    int pairs = 0, last = -1;
    for (const auto f : m.faces()) {
        int lo = -1;
        for (const auto v : m.fv_range(f)) {
            if (st.role(v) != VertexRole::interior) {
                lo = -1;
                break;
            }
            lo = lo < 0 ? v.idx() : std::min(lo, v.idx());
        }
        if (lo >= 0 && last >= 0) {
            face_gap += std::abs(lo - last);
            ++pairs;
        }
        last = lo;
    }
    ASSERT_GT(pairs, 5000);
    EXPECT_LT(face_gap / pairs, 0.02 * interior) << "mean gap " << face_gap / pairs << " of " << interior;
}

TEST(Source, BadOptions) {
    const BladeSurface blade(generate_blade(preset("rotor88")));
    SourceOptions o;
    o.tuning.source_span = 1.5;
    EXPECT_THROW(build_source(blade, o), InvalidInputError);
    o = {};
    o.ogrid.ni = 8;
    EXPECT_THROW(build_source(blade, o), InvalidInputError);
    o = {};
    o.layers = 1;
    EXPECT_THROW(build_source(blade, o), InvalidInputError);
    o = {};
    o.inlet = 0.0;  // inside the blade
    EXPECT_THROW(build_source(blade, o), InvalidInputError);
    // A first cell so large that the O-grid cannot fit in the passage.
    o = {};
    o.ogrid.first_cell = 0.05;
    EXPECT_THROW(build_source(blade, o), MeshingError);
}

// Thick (20 .. 24 %), strongly cambered (117 .. 120 deg) sections whose inscribed-circle camber
// line turns back upstream close to an edge: the turning end pieces are cut off and the periodic
// boundaries follow the rest (stress run seeds 60 and 67 exited 2 before).
TEST(Source, CamberLineTurningBackAtAnEdge) {
    for (std::uint64_t seed : {60u, 67u}) {
        const RandomBlade rb = random_blade(seed);
        const BladeSurface blade(generate_blade(rb.design));
        SourceOptions o;
        o.layers = rb.layers;
        SourceReport rep;
        std::unique_ptr<LayerStack> st;
        ASSERT_NO_THROW(st = std::make_unique<LayerStack>(build_source(blade, o, &rep))) << "seed " << seed;
        check_stack(*st, rep, "random " + std::to_string(seed), 480);
    }
}
