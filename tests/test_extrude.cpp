#include "turbo/advance.h"
#include "turbo/blade_surface.h"
#include "turbo/error.h"
#include "turbo/extrude.h"
#include "turbo/map.h"
#include "turbo/preset.h"
#include "turbo/source.h"
#include "turbo/volume_io.h"
#include "turbo/volume_mesh.h"

#include <gtest/gtest.h>
#include <boost/multiprecision/cpp_int.hpp>

#include <algorithm>
#include <array>
#include <cstring>
#include <map>
#include <random>
#include <regex>
#include <set>
#include <sstream>

using namespace turbo;

namespace {

// A small smoothed and swapped stack of a preset (the layer-advancing chain).
LayerStack make_stack(const std::string& name, int layers) {
    SourceOptions o;
    o.layers = layers;
    LayerStack st = build_source(BladeSurface(generate_blade(preset(name))), o);
    advance_layers(st);
    return st;
}

const LayerStack& stack_of(const std::string& name) {
    static std::map<std::string, LayerStack> cache;
    auto it = cache.find(name);
    if (it == cache.end()) it = cache.emplace(name, make_stack(name, 7)).first;
    return it->second;
}

std::size_t triangles(const LayerStack& st) { return st.mesh().n_faces(); }
std::size_t quads(const LayerStack& st) { return static_cast<std::size_t>(st.ni()) * (st.nj() - 1); }

class Extrude : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(Extrude, CellsAreLayersMinusOneTimesTrianglesAndQuads) {
    const LayerStack& st = stack_of(GetParam());
    const VolumeMesh vm = extrude(st);
    const std::size_t L1 = static_cast<std::size_t>(st.layer_count() - 1);
    ASSERT_EQ(vm.cells.size(), 2u);
    EXPECT_EQ(vm.cells[0].type, CellType::hex);
    EXPECT_EQ(vm.cells[0].size(), L1 * quads(st));
    EXPECT_EQ(vm.cells[1].type, CellType::prism);
    EXPECT_EQ(vm.cells[1].size(), L1 * triangles(st));
    EXPECT_EQ(vm.nodes.size(), static_cast<std::size_t>(st.layer_count()) * (st.mesh().n_vertices() + quads(st)));
    // Layer by layer: every cell joins layer k to layer k + 1.
    for (const CellBlock& b : vm.cells)
        for (std::size_t c = 0; c < b.size(); ++c) {
            const int half = b.nodes_per_cell() / 2;
            for (int i = 0; i < b.nodes_per_cell(); ++i)
                ASSERT_EQ(b.nodes[c * static_cast<std::size_t>(b.nodes_per_cell()) + static_cast<std::size_t>(i)] /
                              vm.nodes_per_layer,
                          b.layer[c] + (i < half ? 0 : 1));
        }
}

TEST_P(Extrude, EveryCellIsRightHandedWithPositiveVolume) {
    const VolumeMesh vm = extrude(stack_of(GetParam()));
    const VolumeCheck c = check_volume(vm, 2);
    EXPECT_EQ(c.invalid_cells, 0u) << c.describe();
    EXPECT_EQ(c.cells, vm.cell_count());
    EXPECT_GT(c.min_volume, 0.0);
    for (const CellBlock& b : vm.cells)
        for (std::size_t i = 0; i < b.size(); ++i) ASSERT_GT(cell_volume(vm, b, i), 0.0);
}

TEST_P(Extrude, PeriodicSurfacesMatchNodeForNode) {
    const LayerStack& st = stack_of(GetParam());
    const VolumeMesh vm = extrude(st);
    ASSERT_FALSE(vm.periodic.empty());
    const std::size_t per_layer = vm.periodic.size() / static_cast<std::size_t>(st.layer_count());
    EXPECT_EQ(per_layer * static_cast<std::size_t>(st.layer_count()), vm.periodic.size());
    double scale = 0.0;
    for (const Vec3& p : vm.nodes) scale = std::max(scale, p.norm());
    for (const auto& [lo, up] : vm.periodic) {
        const Vec3 d =
            vm.periodic_image(vm.nodes[static_cast<std::size_t>(lo)]) - vm.nodes[static_cast<std::size_t>(up)];
        ASSERT_LE(d.norm(), 1e-12 * scale) << lo << " -> " << up;
    }
    // The lower patch's faces map onto the upper patch's faces.
    std::map<NodeId, NodeId> image(vm.periodic.begin(), vm.periodic.end());
    std::set<std::vector<NodeId>> upper;
    const PatchFaces& U = vm.patch(Patch::periodic_upper);
    for (std::size_t f = 0; f < U.quads.size(); f += 4) {
        std::vector<NodeId> q(U.quads.begin() + static_cast<std::ptrdiff_t>(f),
                              U.quads.begin() + static_cast<std::ptrdiff_t>(f + 4));
        std::sort(q.begin(), q.end());
        upper.insert(q);
    }
    const PatchFaces& D = vm.patch(Patch::periodic_lower);
    ASSERT_EQ(D.quads.size(), U.quads.size());
    for (std::size_t f = 0; f < D.quads.size(); f += 4) {
        std::vector<NodeId> q;
        for (std::size_t i = 0; i < 4; ++i) {
            ASSERT_TRUE(image.count(D.quads[f + i]));
            q.push_back(image[D.quads[f + i]]);
        }
        std::sort(q.begin(), q.end());
        EXPECT_TRUE(upper.count(q));
    }
    EXPECT_LE(check_volume(vm).max_periodic_error, 1e-12);
}

TEST_P(Extrude, PatchFaceCountsAndOutwardNormals) {
    const LayerStack& st = stack_of(GetParam());
    const VolumeMesh vm = extrude(st);
    const std::size_t L1 = static_cast<std::size_t>(st.layer_count() - 1);
    EXPECT_EQ(vm.patch(Patch::hub).triangles.size(), 3 * triangles(st));
    EXPECT_EQ(vm.patch(Patch::hub).quads.size(), 4 * quads(st));
    EXPECT_EQ(vm.patch(Patch::shroud).size(), triangles(st) + quads(st));
    EXPECT_EQ(vm.patch(Patch::blade).quads.size(), 4 * L1 * static_cast<std::size_t>(st.ni()));
    // The outer sides: every boundary edge of the triangle region not on the ring, per layer.
    std::size_t outer = 0;
    for (const auto e : st.mesh().edges())
        if (st.mesh().is_boundary(e)) {
            const auto h = st.mesh().halfedge_handle(e, 0);
            const bool ring = st.role(st.mesh().from_vertex_handle(h)) == VertexRole::interface &&
                              st.role(st.mesh().to_vertex_handle(h)) == VertexRole::interface;
            outer += ring ? 0 : 1;
        }
    std::size_t sides = 0;
    for (Patch p : {Patch::inlet, Patch::outlet, Patch::periodic_lower, Patch::periodic_upper}) {
        EXPECT_GT(vm.patch(p).size(), 0u) << patch_name(p);
        EXPECT_EQ(vm.patch(p).size() % L1, 0u);
        sides += vm.patch(p).size();
    }
    EXPECT_EQ(sides, outer * L1);
    // Outward: each boundary face's normal points away from its cell's centroid.
    std::map<std::vector<NodeId>, Vec3> centroid;  // cell faces' sorted nodes -> cell centroid
    for (const CellBlock& b : vm.cells)
        for (std::size_t c = 0; c < b.size(); ++c) {
            const NodeId* n = b.nodes.data() + c * static_cast<std::size_t>(b.nodes_per_cell());
            const int h = b.nodes_per_cell() / 2;
            Vec3 g = Vec3::Zero();
            for (int i = 0; i < 2 * h; ++i) g += vm.nodes[static_cast<std::size_t>(n[i])] / (2.0 * h);
            std::vector<NodeId> bottom(n, n + h), top(n + h, n + 2 * h);
            std::sort(bottom.begin(), bottom.end());
            std::sort(top.begin(), top.end());
            centroid[bottom] = g;
            centroid[top] = g;
            for (int i = 0; i < h; ++i) {
                std::vector<NodeId> side{n[i], n[(i + 1) % h], n[h + i], n[h + (i + 1) % h]};
                std::sort(side.begin(), side.end());
                centroid[side] = g;
            }
        }
    for (int p = 0; p < patch_count; ++p) {
        const PatchFaces& pf = vm.patches[static_cast<std::size_t>(p)];
        for (int nv : {3, 4}) {
            const auto& ids = nv == 3 ? pf.triangles : pf.quads;
            for (std::size_t f = 0; f < ids.size(); f += static_cast<std::size_t>(nv)) {
                std::vector<NodeId> key(ids.begin() + static_cast<std::ptrdiff_t>(f),
                                        ids.begin() + static_cast<std::ptrdiff_t>(f) + nv);
                Vec3 c = Vec3::Zero(), normal = Vec3::Zero();
                for (int i = 0; i < nv; ++i) {
                    const Vec3& a = vm.nodes[static_cast<std::size_t>(key[static_cast<std::size_t>(i)])];
                    const Vec3& b = vm.nodes[static_cast<std::size_t>(key[static_cast<std::size_t>((i + 1) % nv)])];
                    normal += a.cross(b);
                    c += a / nv;
                }
                std::sort(key.begin(), key.end());
                ASSERT_TRUE(centroid.count(key)) << patch_name(static_cast<Patch>(p)) << " face "
                                                 << f / static_cast<std::size_t>(nv) << " is no cell's face";
                ASSERT_GT(normal.dot(c - centroid[key]), 0.0)
                    << patch_name(static_cast<Patch>(p)) << " face " << f / static_cast<std::size_t>(nv);
            }
        }
    }
}

TEST_P(Extrude, TetsAreConforming) {
    const LayerStack& st = stack_of(GetParam());
    const VolumeMesh vm = extrude(st, {.tets = true});
    ASSERT_EQ(vm.cells.size(), 1u);
    const CellBlock& t = vm.cells[0];
    EXPECT_EQ(t.type, CellType::tet);
    const std::size_t L1 = static_cast<std::size_t>(st.layer_count() - 1);
    // 3 per prism (a hexahedron is two), 8 for a prism split about its centroid (a node added
    // after the layers' nodes).
    const std::size_t layer_nodes =
        static_cast<std::size_t>(st.layer_count()) * static_cast<std::size_t>(vm.nodes_per_layer);
    ASSERT_GE(vm.nodes.size(), layer_nodes);
    const std::size_t centroids = vm.nodes.size() - layer_nodes;
    EXPECT_LE(centroids, L1 * (triangles(st) + 2 * quads(st)) / 100) << "more than 1 % of the prisms need a centroid";
    EXPECT_EQ(t.size(), L1 * (3 * triangles(st) + 6 * quads(st)) + 5 * centroids);
    const VolumeCheck c = check_volume(vm);
    EXPECT_EQ(c.invalid_cells, 0u) << c.describe();
    // Every triangle face: in two tetrahedra, or in one and on a boundary patch.
    std::map<std::array<NodeId, 3>, int> count;
    auto key = [](NodeId a, NodeId b, NodeId c) {
        std::array<NodeId, 3> k{a, b, c};
        std::sort(k.begin(), k.end());
        return k;
    };
    for (std::size_t i = 0; i < t.size(); ++i) {
        const NodeId* n = t.nodes.data() + 4 * i;
        for (int f = 0; f < 4; ++f) ++count[key(n[(f + 1) % 4], n[(f + 2) % 4], n[(f + 3) % 4])];
    }
    std::set<std::array<NodeId, 3>> boundary;
    for (const PatchFaces& p : vm.patches) {
        EXPECT_TRUE(p.quads.empty());
        for (std::size_t f = 0; f < p.triangles.size(); f += 3)
            EXPECT_TRUE(boundary.insert(key(p.triangles[f], p.triangles[f + 1], p.triangles[f + 2])).second);
    }
    std::size_t interior = 0;
    for (const auto& [k, n] : count) {
        if (boundary.count(k)) {
            ASSERT_EQ(n, 1);
        } else {
            ASSERT_EQ(n, 2);
            ++interior;
        }
    }
    EXPECT_EQ(boundary.size(), count.size() - interior);
    // Closed and outward: with conforming tetrahedra the divergence theorem holds exactly,
    // sum over boundary triangles of (x . n) area = 3 V.
    double flux = 0.0, volume = 0.0;
    for (const PatchFaces& p : vm.patches)
        for (std::size_t f = 0; f < p.triangles.size(); f += 3) {
            const Vec3 &A = vm.nodes[static_cast<std::size_t>(p.triangles[f])],
                       &B = vm.nodes[static_cast<std::size_t>(p.triangles[f + 1])],
                       &C = vm.nodes[static_cast<std::size_t>(p.triangles[f + 2])];
            flux += A.dot((B - A).cross(C - A)) / 2.0;
        }
    for (std::size_t i = 0; i < t.size(); ++i) volume += cell_volume(vm, t, i);
    EXPECT_NEAR(flux / 3.0, volume, 1e-9 * volume);
    // Both periodic surfaces split alike.
    std::map<NodeId, NodeId> image(vm.periodic.begin(), vm.periodic.end());
    std::set<std::array<NodeId, 3>> upper;
    const auto& U = vm.patch(Patch::periodic_upper).triangles;
    for (std::size_t f = 0; f < U.size(); f += 3) upper.insert(key(U[f], U[f + 1], U[f + 2]));
    const auto& D = vm.patch(Patch::periodic_lower).triangles;
    for (std::size_t f = 0; f < D.size(); f += 3)
        EXPECT_TRUE(upper.count(key(image[D[f]], image[D[f + 1]], image[D[f + 2]])));
}

INSTANTIATE_TEST_SUITE_P(Presets, Extrude, ::testing::Values("rotor88", "flared", "cascade"));

TEST(ExtrudeCheck, AnInvertedCellIsNamedWithItsLayerAndCorner) {
    LayerStack st = stack_of("cascade");
    // Push an interior vertex of layer 3 across its neighbours: its prisms fold.
    OpenMesh::VertexHandle v;
    for (const auto u : st.mesh().vertices())
        if (!v.is_valid() && st.role(u) == VertexRole::interior) v = u;
    // Three times as far as to a neighbour, beyond it (a push by the sum over the neighbours
    // is nothing where the vertex sits at their centroid).
    const Vec2 p = st.point(3, v), q = st.point(3, *st.mesh().vv_range(v).begin());
    st.set_point(3, v, p + 3.0 * (q - p));
    const VolumeMesh vm = extrude(st);
    const VolumeCheck c = check_volume(vm);
    EXPECT_GT(c.invalid_cells, 0u);
    EXPECT_TRUE(c.first_layer == 2 || c.first_layer == 3) << c.first_layer;
    // The corner named is one of the moved vertex's twins (on layer 3), or a neighbour of it.
    ASSERT_GE(c.first_corner, 0);
    ASSERT_LT(c.first_corner, 6);
    EXPECT_EQ(vm.cells[static_cast<std::size_t>(c.first_type == CellType::hex ? 0 : 1)]
                  .nodes[c.first_cell * 6 + static_cast<std::size_t>(c.first_corner)],
              c.first_node);
    EXPECT_NE(c.describe().find("between layers"), std::string::npos) << c.describe();
    EXPECT_THROW(certify_volume(vm), MeshingError);
}

namespace {

// One prism whose top triangle (at height h) is turned by `degrees` about its centroid.
VolumeMesh turned_prism(double degrees, double h = 0.05) {
    VolumeMesh vm;
    vm.kind = MachineKind::cascade;
    vm.period = 10.0;
    vm.layers = 2;
    vm.nodes_per_layer = 3;
    const double t = degrees * 3.14159265358979323846 / 180.0;
    const Vec3 c(1.0 / 3.0, 1.0 / 3.0, 0.0);
    const Vec3 bottom[3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    for (const Vec3& p : bottom) vm.nodes.push_back(p);
    for (const Vec3& p : bottom) {
        const Vec3 d = p - c;
        vm.nodes.push_back(
            c + Vec3(std::cos(t) * d.x() - std::sin(t) * d.y(), std::sin(t) * d.x() + std::cos(t) * d.y(), h));
    }
    vm.cells.push_back({CellType::prism, {0, 1, 2, 3, 4, 5}, {0}});
    return vm;
}

// The Jacobian of the linear prism, sampled.
double min_sampled_jacobian(const VolumeMesh& vm) {
    const auto& X = vm.nodes;
    double lo = 1e300;
    for (int iu = 0; iu <= 10; ++iu)
        for (int iv = 0; iu + iv <= 10; ++iv)
            for (int iw = 0; iw <= 400; ++iw) {
                const double u = iu / 10.0, v = iv / 10.0, w = iw / 400.0;
                const Vec3 du = (1 - w) * (X[1] - X[0]) + w * (X[4] - X[3]);
                const Vec3 dv = (1 - w) * (X[2] - X[0]) + w * (X[5] - X[3]);
                const Vec3 dw = (X[3] - X[0]) * (1 - u - v) + (X[4] - X[1]) * u + (X[5] - X[2]) * v;
                lo = std::min(lo, du.cross(dv).dot(dw));
            }
    return lo;
}

}  // namespace

namespace {

using boost::multiprecision::cpp_int;
struct I3 {
    cpp_int x, y, z;
};
I3 sub(const I3& a, const I3& b) { return I3{a.x - b.x, a.y - b.y, a.z - b.z}; }
cpp_int triple(const I3& a, const I3& b, const I3& c) {
    return a.x * (b.y * c.z - b.z * c.y) - a.y * (b.x * c.z - b.z * c.x) + a.z * (b.x * c.y - b.y * c.x);
}

// Points as exact integers, all scaled by one power of two (doubles are dyadic rationals).
std::vector<I3> exact_points(const std::vector<Vec3>& P) {
    int low = 0;  // the lowest bit of any coordinate: all are integers times 2^low
    for (const Vec3& p : P)
        for (int i = 0; i < 3; ++i)
            if (p[i] != 0.0) {
                int e = 0;
                std::frexp(p[i], &e);
                low = std::min(low, e - 53);
            }
    auto exact = [&](double v) {
        if (v == 0.0) return cpp_int(0);
        int e = 0;
        const double m = std::frexp(v, &e);  // v = m 2^e, 0.5 <= |m| < 1
        return cpp_int(std::llround(std::ldexp(m, 53))) *
               boost::multiprecision::pow(cpp_int(2), static_cast<unsigned>(e - 53 - low));
    };
    std::vector<I3> X;
    for (const Vec3& p : P) X.push_back({exact(p.x()), exact(p.y()), exact(p.z())});
    return X;
}

// The exact verdict of check_cell on a prism, from its coordinates as exact dyadic rationals:
// every corner tetrahedron positive and, along each vertical edge, S > 0 or S^2 < 4 q0 q1.
bool prism_valid_exactly(const std::vector<Vec3>& P) {
    const std::vector<I3> X = exact_points(P);
    for (std::size_t i = 0; i < 3; ++i) {
        const std::size_t a = (i + 1) % 3, b = (i + 2) % 3;
        const I3 b1 = sub(X[a], X[i]), b2 = sub(X[b], X[i]), t1 = sub(X[a + 3], X[i + 3]), t2 = sub(X[b + 3], X[i + 3]),
                 h = sub(X[i + 3], X[i]);
        const cpp_int q0 = triple(b1, b2, h), q1 = triple(t1, t2, h);  // the corner tetrahedra at i and i'
        if (q0 <= 0 || q1 <= 0) return false;
        const cpp_int S = triple(b1, t2, h) + triple(t1, b2, h);
        if (!(S > 0 || S * S < 4 * q0 * q1)) return false;
    }
    return true;
}

// A random placement of a test cell: scaled to 1e-3 .. 1e2, on odd trials 1e3 away from the
// origin, and where asked stretched by up to 1e150 one way and 1e-150 another (products of
// differences underflow).
struct Placement {
    double size;
    Vec3 origin, stretch;
    Vec3 operator()(const Vec3& p) const { return (origin + size * p).cwiseProduct(stretch); }
};
Placement random_placement(std::mt19937_64& rng, int trial, bool stretched) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    Placement pl{std::pow(10.0, -3.0 + 5.0 * unit(rng)), trial % 2 ? Vec3(1e3, -1e3, 5e2) : Vec3::Zero(), Vec3::Ones()};
    if (stretched)
        for (int i = 0; i < 3; ++i) pl.stretch[i] = std::pow(10.0, -150.0 + 300.0 * unit(rng));
    return pl;
}

}  // namespace

// The certificate is exact: prisms around the twist limit (tops turned 60 .. 180 deg), of sizes
// 1e-3 .. 1e2, 1e3 away from the origin or not, and half of them stretched by up to 1e150 one
// way and 1e-150 another (products of differences underflow), are judged as exact arithmetic
// judges them.
TEST(ExtrudeCheck, PrismsNearTheTwistLimitAreJudgedExactly) {
    std::mt19937_64 rng(20261218);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    int valid = 0, invalid = 0;
    for (int trial = 0; trial < 3000; ++trial) {
        const Placement place = random_placement(rng, trial, trial % 4 >= 2);
        VolumeMesh vm = turned_prism(60.0 + 120.0 * unit(rng), 0.02 + unit(rng));
        for (Vec3& p : vm.nodes) {
            p += 0.05 * Vec3(unit(rng), unit(rng), unit(rng));
            p = place(p);
        }
        const bool ok = prism_valid_exactly(vm.nodes);
        (ok ? valid : invalid) += 1;
        EXPECT_EQ(check_volume(vm).invalid_cells, ok ? 0u : 1u) << "trial " << trial;
    }
    // Both verdicts occur often, so the comparison can fail either way.
    EXPECT_GT(valid, 200) << invalid;
    EXPECT_GT(invalid, 200) << valid;
}

// Corner tetrahedra are decided in doubles where the determinant clears its rounding bound and
// exactly otherwise: tetrahedra whose fourth corner lies on the plane of the other three up to
// rounding (of sizes 1e-3 .. 1e2, 1e3 away from the origin or not, a quarter stretched by up to
// 1e150 one way and 1e-150 another) get the exact sign's verdict.
TEST(ExtrudeCheck, NearlyFlatTetrahedraAreJudgedExactly) {
    std::mt19937_64 rng(20261219);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    int valid = 0, invalid = 0;
    for (int trial = 0; trial < 4000; ++trial) {
        const Placement place = random_placement(rng, trial, trial % 4 == 3);
        VolumeMesh vm;
        vm.kind = MachineKind::cascade;
        vm.period = 10.0;
        for (int i = 0; i < 3; ++i) vm.nodes.push_back(Vec3(unit(rng), unit(rng), unit(rng)));
        const Vec3 n = (vm.nodes[1] - vm.nodes[0]).cross(vm.nodes[2] - vm.nodes[0]);
        const double u = unit(rng), v = (1.0 - u) * unit(rng);
        // On the plane, or a few rounding units off it either way, or clearly off (a tenth).
        const double off = trial % 8 == 0 ? 0.1 * (unit(rng) - 0.5) : (std::floor(5.0 * unit(rng)) - 2.0) * 0x1p-52;
        vm.nodes.push_back(vm.nodes[0] + u * (vm.nodes[1] - vm.nodes[0]) + v * (vm.nodes[2] - vm.nodes[0]) + off * n);
        for (Vec3& p : vm.nodes) p = place(p);
        vm.cells.push_back({CellType::tet, {0, 1, 2, 3}, {0}});
        const std::vector<I3> X = exact_points(vm.nodes);
        const bool ok = triple(sub(X[1], X[0]), sub(X[2], X[0]), sub(X[3], X[0])) > 0;
        (ok ? valid : invalid) += 1;
        EXPECT_EQ(check_volume(vm).invalid_cells, ok ? 0u : 1u) << "trial " << trial;
    }
    // Both verdicts occur often, so the comparison can fail either way.
    EXPECT_GT(valid, 500) << invalid;
    EXPECT_GT(invalid, 500) << valid;
}

// A prism twisted along all three vertical edges, stretched by 2^340 one way and 2^-545 the
// others: in doubles the y-z products underflow to 0 and S comes out positive, though exactly
// it is negative. Found in review of the plain-double filter, which now leaves such cells to
// interval and exact arithmetic.
TEST(ExtrudeCheck, ATwistedPrismWhoseProductsUnderflowIsInvalid) {
    VolumeMesh vm = turned_prism(0.0);
    const double X = std::ldexp(1.0, 340), Y = std::ldexp(1.0, -545);
    vm.nodes = {{0, 0, 0},
                {0.5 * X, Y, 0},
                {X, 0, Y},
                {-3.875 * X, 0, -4 * Y},
                {-3.875 * X, -Y, -3.5 * Y},
                {-4.625 * X, 0.5 * Y, -5 * Y}};
    ASSERT_FALSE(prism_valid_exactly(vm.nodes));
    const VolumeCheck r = check_volume(vm);
    EXPECT_EQ(r.invalid_cells, 1u);
    EXPECT_EQ(r.first_what, "twisted side faces along the vertical edge");
}

TEST(ExtrudeCheck, TwistedPrismFailsEvenWithPositiveCorners) {
    // All six corner tetrahedra positive, but the Jacobian changes sign inside (along the edge
    // from corner 0: its side faces twist too far).
    VolumeMesh vm = turned_prism(0.0);
    const Vec3 lift[3] = {{0.8028549152229671, -0.9388200339328929, 0.005089172198692163},
                          {0.08282494558699316, 0.8782983255570211, 0.07624084753764249},
                          {-0.5668012057387732, -0.15576684883456537, 0.005808157514973586}};
    for (int i = 0; i < 3; ++i)
        vm.nodes[static_cast<std::size_t>(i + 3)] = vm.nodes[static_cast<std::size_t>(i)] + lift[i];
    const auto& X = vm.nodes;
    auto orient = [&](int p, int q, int r, int s) { return (X[q] - X[p]).cross(X[r] - X[p]).dot(X[s] - X[p]); };
    for (int i = 0; i < 3; ++i) {
        const int a = (i + 1) % 3, b = (i + 2) % 3;
        ASSERT_GT(orient(i, a, b, i + 3), 0.0);
        ASSERT_GT(orient(i + 3, b + 3, a + 3, i), 0.0);
    }
    ASSERT_LT(min_sampled_jacobian(vm), 0.0);
    const VolumeCheck r = check_volume(vm);
    EXPECT_EQ(r.invalid_cells, 1u);
    EXPECT_EQ(r.first_what, "twisted side faces along the vertical edge");
    // Turned a little, or sheared far (the top shifted by ten times its size), it is valid:
    // the test is exact for the linear prism, not a bound on the shape.
    for (double degrees : {0.0, 20.0, 60.0}) {
        vm = turned_prism(degrees);
        ASSERT_GT(min_sampled_jacobian(vm), 0.0) << degrees;
        EXPECT_EQ(check_volume(vm).invalid_cells, 0u) << degrees;
    }
    vm = turned_prism(10.0);
    for (int i = 3; i < 6; ++i) vm.nodes[static_cast<std::size_t>(i)] += Vec3(10.0, -7.0, 0.0);
    ASSERT_GT(min_sampled_jacobian(vm), 0.0);
    EXPECT_EQ(check_volume(vm).invalid_cells, 0u);
}

TEST(ExtrudeCheck, JacobianTestAgreesWithSamplingOnRandomPrisms) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> U(-0.5, 0.5);
    int valid = 0, invalid = 0, checked = 0;
    for (int trial = 0; trial < 3000; ++trial) {
        VolumeMesh vm = turned_prism(0.0, 0.1);  // tops moved by up to one side across, heights 0 .. 0.2
        for (int i = 3; i < 6; ++i) vm.nodes[static_cast<std::size_t>(i)] += Vec3(2 * U(rng), 2 * U(rng), 0.2 * U(rng));
        const auto& X = vm.nodes;
        auto orient = [&](int p, int q, int r, int s) { return (X[q] - X[p]).cross(X[r] - X[p]).dot(X[s] - X[p]); };
        bool corners = true;
        for (int i = 0; i < 3; ++i) {
            const int a = (i + 1) % 3, b = (i + 2) % 3;
            corners = corners && orient(i, a, b, i + 3) > 0.0 && orient(i + 3, b + 3, a + 3, i) > 0.0;
        }
        if (!corners) continue;
        const double sampled = min_sampled_jacobian(vm);
        if (std::abs(sampled) < 1e-4) continue;  // too close to call by sampling
        const bool ok = check_volume(vm).invalid_cells == 0;
        ASSERT_EQ(ok, sampled > 0.0) << trial;
        ++(ok ? valid : invalid);
        ++checked;
    }
    EXPECT_GT(valid, 100);
    EXPECT_GT(invalid, 10);
}

TEST(ExtrudeCheck, TwistedHexahedronFails) {
    // A unit square whose top corners are lifted with sideways shifts: every corner tetrahedron
    // is positive, but along a vertical edge the Jacobian changes sign.
    VolumeMesh vm;
    vm.kind = MachineKind::cascade;
    vm.period = 10.0;
    const Vec3 sq[4] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    const Vec3 lift[4] = {{-0.38599953210201643, 0.8928446665764567, 0.0020929939156537902},
                          {-0.20441460167213754, 0.4238179529650652, 0.12147138349477826},
                          {0.6664224299870185, 0.2999839145580607, 0.17449539662459151},
                          {0.9358234950476529, 0.7243432587375669, 0.12053268963282589}};
    for (const Vec3& p : sq) vm.nodes.push_back(p);
    for (int i = 0; i < 4; ++i) vm.nodes.push_back(sq[i] + lift[i]);
    vm.cells.push_back({CellType::hex, {0, 1, 2, 3, 4, 5, 6, 7}, {0}});
    const auto& X = vm.nodes;
    auto orient = [&](int p, int q, int r, int s) { return (X[q] - X[p]).cross(X[r] - X[p]).dot(X[s] - X[p]); };
    for (int i = 0; i < 4; ++i) {
        const int a = (i + 1) % 4, b = (i + 3) % 4;
        ASSERT_GT(orient(i, a, b, i + 4), 0.0);
        ASSERT_GT(orient(i + 4, b + 4, a + 4, i), 0.0);
    }
    // The trilinear Jacobian along the vertical edges, sampled: somewhere negative.
    double lo = 1e300;
    for (int i = 0; i < 4; ++i) {
        const int a = (i + 1) % 4, b = (i + 3) % 4;
        for (int s = 0; s <= 400; ++s) {
            const double w = s / 400.0;
            const Vec3 du = (1 - w) * (X[a] - X[i]) + w * (X[a + 4] - X[i + 4]);
            const Vec3 dv = (1 - w) * (X[b] - X[i]) + w * (X[b + 4] - X[i + 4]);
            lo = std::min(lo, du.cross(dv).dot(X[i + 4] - X[i]));
        }
    }
    ASSERT_LT(lo, 0.0);
    const VolumeCheck r = check_volume(vm);
    EXPECT_EQ(r.invalid_cells, 1u);
    EXPECT_EQ(r.first_what, "twisted side faces along the vertical edge");
    // Lifted straight up it passes.
    for (int i = 0; i < 4; ++i) vm.nodes[static_cast<std::size_t>(4 + i)] = sq[i] + Vec3(0, 0, 0.2);
    EXPECT_EQ(check_volume(vm).invalid_cells, 0u);
}

TEST(ExtrudeCheck, NonFiniteCoordinatesAreRefused) {
    LayerStack st = stack_of("cascade");
    for (const auto v : st.mesh().vertices())
        if (st.role(v) == VertexRole::interior) {
            st.set_point(2, v, Vec2(std::nan(""), 0.0));
            break;
        }
    EXPECT_THROW(extrude(st), InvalidInputError);
}

TEST(ExtrudeCheck, UnsetLayersAreRefused) {
    SourceOptions o;
    o.layers = 3;
    const LayerStack st = build_source(BladeSurface(generate_blade(preset("cascade"))), o);
    EXPECT_THROW(extrude(st), InvalidInputError);
}

// The VTU writer streams its appended blocks with offsets computed beforehand: each block's
// UInt64 byte count sits at the offset its DataArray names, the blocks tile the appended data
// exactly, and they hold the mesh (points bit-exact, every cell's nodes and end in the
// connectivity, VTK's cell types, the layers).
TEST(VolumeIO, VtuAppendedBlocksTileTheDataAtTheirOffsets) {
    for (const bool tets : {false, true}) {
        ExtrudeOptions eo;
        eo.tets = tets;
        const VolumeMesh vm = extrude(stack_of("rotor88"), eo);
        std::ostringstream out;
        write_vtu(out, vm);
        const std::string f = out.str();
        const std::string mark = "<AppendedData encoding=\"raw\">\n   _";
        const std::size_t at = f.find(mark);
        ASSERT_NE(at, std::string::npos);
        const std::size_t data = at + mark.size();
        std::vector<std::size_t> offsets;
        const std::string head = f.substr(0, at);
        const std::regex re("offset=\"([0-9]+)\"");
        for (auto it = std::sregex_iterator(head.begin(), head.end(), re); it != std::sregex_iterator(); ++it)
            offsets.push_back(std::stoull((*it)[1].str()));
        ASSERT_EQ(offsets.size(), 5u);  // points, connectivity, offsets, types, layer
        std::size_t cells = 0, entries = 0;
        for (const CellBlock& b : vm.cells) {
            cells += b.size();
            entries += b.size() * static_cast<std::size_t>(b.nodes_per_cell());
        }
        const std::array<std::size_t, 5> bytes{24 * vm.nodes.size(), 8 * entries, 8 * cells, cells, 4 * cells};
        auto count_at = [&](std::size_t o) {
            std::uint64_t n = 0;
            std::memcpy(&n, f.data() + data + o, sizeof n);
            return n;
        };
        std::size_t next = 0;
        for (std::size_t i = 0; i < 5; ++i) {
            ASSERT_EQ(offsets[i], next) << "block " << i;
            ASSERT_LE(data + offsets[i] + 8 + bytes[i], f.size()) << "block " << i;
            ASSERT_EQ(count_at(offsets[i]), bytes[i]) << "block " << i;
            next = offsets[i] + 8 + bytes[i];
        }
        ASSERT_EQ(f.substr(data + next), "\n  </AppendedData>\n</VTKFile>\n");
        const char* block = f.data() + data;
        for (std::size_t v = 0; v < vm.nodes.size(); ++v)
            for (int j = 0; j < 3; ++j) {
                double x = 0.0;
                std::memcpy(&x, block + offsets[0] + 8 + 8 * (3 * v + static_cast<std::size_t>(j)), sizeof x);
                ASSERT_EQ(std::memcmp(&x, &vm.nodes[v][j], sizeof x), 0) << "node " << v;
            }
        // Per cell: its end in the connectivity, its nodes there (ours in VTK's order: the same
        // set), its type and its layer.
        std::size_t c = 0, end = 0;
        for (const CellBlock& b : vm.cells)
            for (std::size_t i = 0; i < b.size(); ++i, ++c) {
                const auto n = static_cast<std::size_t>(b.nodes_per_cell());
                std::vector<std::int64_t> ours(b.nodes.begin() + static_cast<std::ptrdiff_t>(i * n),
                                               b.nodes.begin() + static_cast<std::ptrdiff_t>((i + 1) * n)),
                    theirs(n);
                std::memcpy(theirs.data(), block + offsets[1] + 8 + 8 * end, 8 * n);
                std::sort(ours.begin(), ours.end());
                std::sort(theirs.begin(), theirs.end());
                ASSERT_EQ(theirs, ours) << "cell " << c;
                end += n;
                std::int64_t stop = 0;
                std::memcpy(&stop, block + offsets[2] + 8 + 8 * c, sizeof stop);
                ASSERT_EQ(stop, static_cast<std::int64_t>(end)) << "cell " << c;
                const auto type = static_cast<std::uint8_t>(block[offsets[3] + 8 + c]);
                ASSERT_EQ(type, b.type == CellType::hex ? 12 : b.type == CellType::prism ? 13 : 10) << "cell " << c;
                std::int32_t layer = 0;
                std::memcpy(&layer, block + offsets[4] + 8 + 4 * c, sizeof layer);
                ASSERT_EQ(layer, b.layer[i]) << "cell " << c;
            }
    }
}
