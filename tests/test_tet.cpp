// The boundary surface of a passage, the volume figures, and the TetGen baseline (turbo::tet).

#include "turbo/advance.h"
#include "turbo/blade_surface.h"
#include "turbo/boundary_surface.h"
#include "turbo/error.h"
#include "turbo/extrude.h"
#include "turbo/preset.h"
#include "turbo/source.h"
#include "turbo/tet.h"
#include "turbo/volume_mesh.h"
#include "turbo/volume_stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <set>

using namespace turbo;

namespace {

const LayerStack& stack_of(const std::string& name) {
    static std::map<std::string, LayerStack> cache;
    auto it = cache.find(name);
    if (it == cache.end()) {
        SourceOptions o;
        o.layers = 7;
        LayerStack st = build_source(BladeSurface(generate_blade(preset(name))), o);
        advance_layers(st);
        it = cache.emplace(name, std::move(st)).first;
    }
    return it->second;
}

const VolumeMesh& hybrid_of(const std::string& name) {
    static std::map<std::string, VolumeMesh> cache;
    auto it = cache.find(name);
    if (it == cache.end()) it = cache.emplace(name, extrude(stack_of(name))).first;
    return it->second;
}

// TetGen once per blade (rotor88's and flared's 7-layer surfaces take it several seconds).
std::map<std::string, TetReport>& reports() {
    static std::map<std::string, TetReport> r;
    return r;
}
const VolumeMesh& tetgen_of(const std::string& name) {
    static std::map<std::string, VolumeMesh> cache;
    auto it = cache.find(name);
    if (it == cache.end())
        it = cache.emplace(name, tetrahedralize(boundary_surface(hybrid_of(name)), {}, &reports()[name])).first;
    return it->second;
}
const TetReport& tetgen_report(const std::string& name) {
    tetgen_of(name);
    return reports()[name];
}

double signed_volume(const BoundarySurface& s) { return check_surface(s).enclosed_volume; }

class Tet : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(Tet, BoundarySurfaceIsClosedManifoldOutwardAndPeriodic) {
    const VolumeMesh& vm = hybrid_of(GetParam());
    const BoundarySurface s = boundary_surface(vm);
    const SurfaceCheck c = check_surface(s);
    EXPECT_TRUE(c.valid()) << c.describe();
    EXPECT_EQ(c.open_edges, 0u);
    EXPECT_EQ(c.nonmanifold_edges, 0u);
    EXPECT_EQ(c.misoriented_edges, 0u);
    EXPECT_EQ(c.periodic_unmatched, 0u);
    EXPECT_LE(c.max_periodic_error, 1e-12);
    // Euler: a closed surface of genus 1 (the passage's outer boundary around the blade's
    // hole: hub and shroud joined by the outer walls and the blade wall) has V - E + F = 0.
    EXPECT_EQ(static_cast<long>(s.nodes.size()) - static_cast<long>(c.edges) + static_cast<long>(c.triangles), 0);
    // The surface encloses the volume of the passage.
    double volume = 0.0;
    for (const CellBlock& b : vm.cells)
        for (std::size_t k = 0; k < b.size(); ++k) volume += cell_volume(vm, b, k);
    // (Up to the quads' warp: a warped quad split into two triangles bounds a little more or less
    // than the hybrid cell's decomposition into tetrahedra; with 7 layers the side faces twist.)
    EXPECT_NEAR(c.enclosed_volume, volume, 0.03 * volume);
    // Every patch face of the volume mesh gives 1 (triangle) or 2 (quad) triangles of its patch.
    for (int p = 0; p < patch_count; ++p) {
        const PatchFaces& f = vm.patches[static_cast<std::size_t>(p)];
        std::size_t n = 0;
        for (Patch q : s.patch) n += q == static_cast<Patch>(p) ? 1 : 0;
        EXPECT_EQ(n, f.triangles.size() / 3 + 2 * (f.quads.size() / 4)) << patch_name(static_cast<Patch>(p));
    }
    // Nodes keep the volume mesh's coordinates; the periodic pairs are one pitch apart.
    for (std::size_t i = 0; i < s.nodes.size(); ++i)
        ASSERT_EQ(s.nodes[i], vm.nodes[static_cast<std::size_t>(s.volume_node[i])]);
    EXPECT_EQ(s.periodic.size(), vm.periodic.size());
    for (const auto& [a, b] : s.periodic)
        ASSERT_LE(
            (s.periodic_image(s.nodes[static_cast<std::size_t>(a)]) - s.nodes[static_cast<std::size_t>(b)]).norm(),
            1e-12);
}

TEST_P(Tet, TetGenMeshIsValidPeriodicAndKeepsTheSurface) {
    const VolumeMesh& vm = hybrid_of(GetParam());
    const BoundarySurface s = boundary_surface(vm);
    const VolumeMesh& t = tetgen_of(GetParam());
    const TetReport& rep = tetgen_report(GetParam());
    EXPECT_EQ(rep.switches, "pYzQq2/0");
    EXPECT_GT(rep.peak_mb, 0.0);
    const VolumeCheck c = check_volume(t, 2);
    EXPECT_TRUE(c.valid()) << c.describe();
    EXPECT_EQ(c.invalid_cells, 0u);
    EXPECT_EQ(c.periodic_pairs, s.periodic.size());
    EXPECT_LE(c.max_periodic_error, 1e-12);
    EXPECT_GT(c.min_volume, 0.0);
    // The surface's nodes come first, unchanged; the boundary faces are the surface's.
    ASSERT_GE(t.nodes.size(), s.nodes.size());
    for (std::size_t i = 0; i < s.nodes.size(); ++i) ASSERT_EQ(t.nodes[i], s.nodes[i]);
    EXPECT_EQ(rep.boundary_faces, s.triangles.size());
    EXPECT_EQ(rep.steiner_nodes, t.nodes.size() - s.nodes.size());
    // Every boundary triangle is a face of exactly one tetrahedron, every other face of two.
    std::map<std::array<NodeId, 3>, int> faces;
    const CellBlock& b = t.cells.at(0);
    for (std::size_t k = 0; k < b.size(); ++k) {
        const NodeId* n = b.nodes.data() + 4 * k;
        for (int skip = 0; skip < 4; ++skip) {
            std::array<NodeId, 3> f{};
            for (int i = 0, j = 0; i < 4; ++i)
                if (i != skip) f[static_cast<std::size_t>(j++)] = n[i];
            std::sort(f.begin(), f.end());
            ++faces[f];
        }
    }
    std::set<std::array<NodeId, 3>> boundary;
    for (auto tri : s.triangles) {
        std::sort(tri.begin(), tri.end());
        boundary.insert(tri);
    }
    for (const auto& [f, n] : faces) ASSERT_EQ(n, boundary.count(f) ? 1 : 2);
    for (const auto& f : boundary) ASSERT_EQ(faces.count(f), 1u);
    // The tetrahedra fill the passage.
    double volume = 0.0;
    for (std::size_t k = 0; k < b.size(); ++k) volume += cell_volume(t, b, k);
    EXPECT_NEAR(volume, signed_volume(s), 1e-9 * volume);
}

// On the cascade: TetGen's runs on the other 7-layer surfaces take seconds each (with -Y its
// refinement stalls on their tall side faces, see the README).
TEST(TetGen, ReachesATargetNodeCount) {
    const BoundarySurface s = boundary_surface(hybrid_of("cascade"));
    std::vector<TetRun> runs;
    const std::size_t target = 3 * s.nodes.size();
    const VolumeMesh t = tetrahedralize_to_nodes(s, {}, target, 0.05, 6, &runs);
    ASSERT_FALSE(runs.empty());
    EXPECT_EQ(runs.front().max_volume, 0.0);  // first without a bound
    EXPECT_NEAR(static_cast<double>(t.nodes.size()), static_cast<double>(target), 0.05 * static_cast<double>(target));
    EXPECT_TRUE(check_volume(t).valid());
}

TEST_P(Tet, HybridStatsMatchTheOGrid) {
    const VolumeMesh& vm = hybrid_of(GetParam());
    const VolumeStats st = volume_stats(vm, 2);
    EXPECT_EQ(st.nodes, vm.nodes.size());
    EXPECT_EQ(st.hexes + st.prisms, vm.cell_count());
    EXPECT_EQ(st.boundary_faces, vm.face_count());
    EXPECT_EQ(st.wall_faces, vm.patch(Patch::blade).size());
    EXPECT_GT(st.min_scaled_jacobian, 0.0);
    EXPECT_GT(st.min_dihedral, 0.0);
    EXPECT_LT(st.max_dihedral, 180.0);
    // The first cell height: the O-grid's first wall-normal spacing, nearly uniform.
    EXPECT_GT(st.wall_min, 0.0);
    EXPECT_LE(st.wall_min, st.wall_mean);
    EXPECT_LE(st.wall_mean, st.wall_max);
    EXPECT_LT(st.wall_max, 4.0 * st.wall_min);  // one O-grid: the spacing varies little
    // The same figures for the same mesh with 1 and 2 threads.
    const VolumeStats one = volume_stats(vm, 1);
    EXPECT_EQ(one.min_dihedral, st.min_dihedral);
    EXPECT_EQ(one.min_scaled_jacobian, st.min_scaled_jacobian);
    EXPECT_EQ(one.volume, st.volume);
    // The TetGen mesh of the same passage has a coarser wall spacing at the same surface.
    const VolumeStats tg = volume_stats(tetgen_of(GetParam()), 2);
    EXPECT_EQ(tg.wall_faces, 2 * st.wall_faces);
    EXPECT_NEAR(tg.blade_area, st.blade_area, 0.03 * st.blade_area);  // warped quads split: nearly the same area
    EXPECT_NEAR(tg.volume, st.volume, 0.03 * st.volume);
    EXPECT_NEAR(tg.volume, check_surface(boundary_surface(vm)).enclosed_volume, 1e-9 * tg.volume);
    EXPECT_GT(tg.wall_mean, st.wall_mean);
}

INSTANTIATE_TEST_SUITE_P(Blades, Tet, ::testing::Values("rotor88", "flared", "cascade"));

TEST(TetSurface, BrokenSurfacesAreFound) {
    const BoundarySurface good = boundary_surface(hybrid_of("cascade"));
    ASSERT_TRUE(check_surface(good).valid());
    {
        BoundarySurface s = good;  // a hole
        s.triangles.pop_back();
        s.patch.pop_back();
        const SurfaceCheck c = check_surface(s);
        EXPECT_EQ(c.open_edges, 3u);
        EXPECT_FALSE(c.valid());
        EXPECT_NE(c.describe().find("open edges"), std::string::npos);
    }
    {
        BoundarySurface s = good;  // one triangle turned over
        std::swap(s.triangles[10][1], s.triangles[10][2]);
        const SurfaceCheck c = check_surface(s);
        EXPECT_EQ(c.misoriented_edges, 3u);
        EXPECT_FALSE(c.valid());
    }
    {
        BoundarySurface s = good;  // all turned over: inward
        for (auto& t : s.triangles) std::swap(t[1], t[2]);
        const SurfaceCheck c = check_surface(s);
        EXPECT_EQ(c.misoriented_edges, 0u);
        EXPECT_LT(c.enclosed_volume, 0.0);
        EXPECT_FALSE(c.valid());
        EXPECT_THROW(tetrahedralize(s, {}), InvalidInputError);
    }
    {
        BoundarySurface s = good;  // a periodic node off its partner
        s.nodes[static_cast<std::size_t>(s.periodic[3].second)].z() += 1e-6;
        EXPECT_GT(check_surface(s).max_periodic_error, 1e-12);
        EXPECT_FALSE(check_surface(s).valid());
    }
    {
        BoundarySurface s = good;  // a triangle used twice
        s.triangles.push_back(s.triangles[0]);
        s.patch.push_back(s.patch[0]);
        EXPECT_GT(check_surface(s).nonmanifold_edges, 0u);
    }
}

// A self-intersecting surface (one hub node pushed through the shroud): closed and oriented,
// so it passes check_surface, and TetGen's refusal comes back as a MeshingError with its reason.
TEST(TetGen, SelfIntersectingSurfaceIsAMeshingErrorWithTetGensReason) {
    const VolumeMesh& vm = hybrid_of("cascade");
    BoundarySurface s = boundary_surface(vm);
    // A hub node away from every other patch.
    std::vector<int> patches(s.nodes.size(), 0);
    for (std::size_t t = 0; t < s.triangles.size(); ++t)
        for (NodeId n : s.triangles[t]) patches[static_cast<std::size_t>(n)] |= 1 << static_cast<int>(s.patch[t]);
    double zmin = s.nodes[0].z(), zmax = zmin;
    for (const Vec3& p : s.nodes) zmin = std::min(zmin, p.z()), zmax = std::max(zmax, p.z());
    std::size_t moved = s.nodes.size();
    for (std::size_t i = 0; i < s.nodes.size() && moved == s.nodes.size(); ++i)
        if (patches[i] == 1 << static_cast<int>(Patch::hub)) moved = i;
    ASSERT_LT(moved, s.nodes.size());
    s.nodes[moved].z() = zmax + 0.5 * (zmax - zmin);  // through the shroud
    const SurfaceCheck c = check_surface(s);
    EXPECT_EQ(c.open_edges + c.misoriented_edges + c.nonmanifold_edges, 0u);
    try {
        tetrahedralize(s, {});
        FAIL() << "TetGen meshed a self-intersecting surface";
    } catch (const MeshingError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("TetGen failed"), std::string::npos) << what;
        EXPECT_NE(what.find("the surface intersects itself"), std::string::npos) << what;
        EXPECT_NE(what.find("the first triangle"), std::string::npos) << what;  // named, with its patch
        EXPECT_EQ(what.find('\n'), std::string::npos) << what;                  // one line
    }
}

TEST(TetGen, SwitchesAreCheckedAndSpelledOut) {
    TetOptions o;
    EXPECT_EQ(tetgen_switches(o), "pYzQq2/0");
    o.min_dihedral = 12.5;
    o.radius_edge = 1.5;
    o.max_volume = 2.5e-9;
    EXPECT_EQ(tetgen_switches(o), "pYzQq1.5/12.5a2.5000000000000001e-09");
    o.quality = false;
    EXPECT_EQ(tetgen_switches(o), "pYzQa2.5000000000000001e-09");
    // TetGen reads q's numbers without an exponent.
    o = {};
    o.min_dihedral = 5e-5;
    EXPECT_EQ(tetgen_switches(o), "pYzQq2/0.00005");
    o.min_dihedral = 0;
    o.radius_edge = 1e6;
    EXPECT_THROW(tetgen_switches(o), InvalidInputError);
    o = {};
    o.radius_edge = 1.0;
    EXPECT_THROW(tetgen_switches(o), InvalidInputError);
    o = {};
    o.min_dihedral = 75;
    EXPECT_THROW(tetgen_switches(o), InvalidInputError);
    o = {};
    o.max_volume = -1;
    EXPECT_THROW(tetgen_switches(o), InvalidInputError);
    o.max_volume = std::nan("");
    EXPECT_THROW(tetgen_switches(o), InvalidInputError);
}

// With -Y TetGen cannot split a tetrahedron whose new node would land on the kept surface, so
// the bound holds inside, not in every tetrahedron at the boundary (on the 7-layer cascade
// about 9 % of them exceed it): it must refine, hold on average and for most.
// TetGen reads back the bounds we give it (a parse of its own), small ones included.
TEST(TetGen, SmallBoundsAreReadAsGiven) {
    const BoundarySurface s = boundary_surface(hybrid_of("cascade"));
    TetOptions o;
    o.min_dihedral = 5e-5;
    o.max_volume = 1e-3;  // above every tetrahedron: no effect
    TetReport rep;
    EXPECT_NO_THROW(tetrahedralize(s, o, &rep));
    EXPECT_EQ(rep.switches, "pYzQq2/0.00005a0.001");
    EXPECT_GT(rep.seconds, 0.0);
}

// A surface naming a node it does not have is refused, not read out of bounds.
TEST(TetSurface, BadIndicesAreRefused) {
    BoundarySurface s = boundary_surface(hybrid_of("cascade"));
    s.triangles[5][1] = static_cast<NodeId>(s.nodes.size());
    EXPECT_THROW(check_surface(s), InvalidInputError);
    EXPECT_THROW(tetrahedralize(s, {}), InvalidInputError);
    s = boundary_surface(hybrid_of("cascade"));
    s.patch.pop_back();
    EXPECT_THROW(check_surface(s), InvalidInputError);
    s = boundary_surface(hybrid_of("cascade"));
    s.periodic.emplace_back(-1, 0);
    EXPECT_THROW(check_surface(s), InvalidInputError);
}

TEST(TetGen, VolumeBoundRefines) {
    const BoundarySurface s = boundary_surface(hybrid_of("cascade"));
    const std::size_t free = tetgen_of("cascade").cells.at(0).size();
    TetOptions o;
    o.max_volume = check_surface(s).enclosed_volume / 20000.0;
    const VolumeMesh t = tetrahedralize(s, o);
    const CellBlock& b = t.cells.at(0);
    EXPECT_GT(b.size(), 20000u);
    EXPECT_GT(b.size(), 2 * free);
    std::size_t over = 0;
    double sum = 0.0;
    for (std::size_t k = 0; k < b.size(); ++k) {
        const double v = cell_volume(t, b, k);
        over += v > o.max_volume * (1 + 1e-9) ? 1 : 0;
        sum += v;
    }
    EXPECT_LT(over, b.size() / 5);
    EXPECT_LT(sum / static_cast<double>(b.size()), o.max_volume);
}

// The figures of single cells, against their closed forms.
namespace {
VolumeMesh one_cell(CellType type, std::vector<Vec3> nodes) {
    VolumeMesh m;
    m.nodes = std::move(nodes);
    CellBlock b;
    b.type = type;
    for (int i = 0; i < b.nodes_per_cell(); ++i) b.nodes.push_back(i);
    b.layer = {0};
    m.cells.push_back(b);
    return m;
}
}  // namespace

TEST(VolumeStats, RegularCellsScoreOne) {
    {
        const double h = std::sqrt(2.0 / 3.0);
        const VolumeMesh m =
            one_cell(CellType::tet, {{0, 0, 0}, {1, 0, 0}, {0.5, std::sqrt(3.0) / 2, 0}, {0.5, std::sqrt(3.0) / 6, h}});
        const VolumeStats s = volume_stats(m);
        const double dihedral = std::acos(1.0 / 3.0) * 180.0 / std::numbers::pi;  // 70.53 deg
        EXPECT_NEAR(s.min_dihedral, dihedral, 1e-9);
        EXPECT_NEAR(s.max_dihedral, dihedral, 1e-9);
        EXPECT_NEAR(s.min_scaled_jacobian, 1.0, 1e-12);
        EXPECT_NEAR(s.volume, 1.0 / (6.0 * std::sqrt(2.0)), 1e-12);
        EXPECT_NEAR(s.mean_edge, 1.0, 1e-12);
        EXPECT_EQ(s.triangle_faces, 2u);  // (4 + no boundary faces listed) / 2
    }
    {
        const VolumeMesh m = one_cell(
            CellType::prism,
            {{0, 0, 0}, {1, 0, 0}, {0.5, std::sqrt(3.0) / 2, 0}, {0, 0, 1}, {1, 0, 1}, {0.5, std::sqrt(3.0) / 2, 1}});
        const VolumeStats s = volume_stats(m);
        EXPECT_NEAR(s.min_dihedral, 60.0, 1e-9);
        EXPECT_NEAR(s.max_dihedral, 90.0, 1e-9);
        EXPECT_NEAR(s.min_scaled_jacobian, 1.0, 1e-12);
    }
    {
        VolumeMesh m = one_cell(
            CellType::hex, {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}});
        // Its bottom face as the blade: the first cell height is the cube's edge.
        m.patches[static_cast<std::size_t>(Patch::blade)].quads = {0, 3, 2, 1};
        const VolumeStats s = volume_stats(m);
        EXPECT_NEAR(s.min_dihedral, 90.0, 1e-9);
        EXPECT_NEAR(s.max_dihedral, 90.0, 1e-9);
        EXPECT_NEAR(s.min_scaled_jacobian, 1.0, 1e-12);
        EXPECT_EQ(s.wall_faces, 1u);
        EXPECT_NEAR(s.wall_mean, 1.0, 1e-12);
        EXPECT_NEAR(s.blade_area, 1.0, 1e-12);
        EXPECT_EQ(s.quad_faces, 3u);  // (6 + 1 boundary) / 2, rounded down: one cell is not a closed mesh
    }
    {
        // A sheared hexahedron: its scaled Jacobian is cos of the shear angle's complement.
        const double t = 0.5;
        const VolumeMesh m =
            one_cell(CellType::hex,
                     {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {t, 0, 1}, {1 + t, 0, 1}, {1 + t, 1, 1}, {t, 1, 1}});
        const VolumeStats s = volume_stats(m);
        EXPECT_NEAR(s.min_scaled_jacobian, 1.0 / std::sqrt(1 + t * t), 1e-12);
        EXPECT_NEAR(s.min_dihedral, std::atan2(1.0, t) * 180.0 / std::numbers::pi, 1e-9);
    }
    {
        // Inverted: negative.
        const VolumeMesh m = one_cell(CellType::tet, {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}});
        EXPECT_LT(volume_stats(m).min_scaled_jacobian, 0.0);
    }
}

TEST(VolumeStats, TetEstimates) {
    // Uniform: volume over the regular tetrahedron of that height, sqrt(3)/8 h^3.
    const TetEstimate e = estimate_tets_for_wall_spacing(1.0, 1.0, 0.01, 0.01, 1.2);
    EXPECT_NEAR(e.uniform, 1.0 / (std::sqrt(3.0) / 8.0 * 1e-6), 1e-3);
    EXPECT_NEAR(e.graded, e.uniform, 1e-3);  // no room to grow
    const TetEstimate g = estimate_tets_for_wall_spacing(1.0, 1.0, 0.001, 0.1, 1.2);
    EXPECT_LT(g.graded, g.uniform);
    // The graded layer's count, closed form, plus the rest of the volume at the far size.
    const double c = std::sqrt(3.0) / 8.0, depth = (0.1 - 0.001) / 0.2;
    EXPECT_NEAR(g.graded, (1.0 / 1e-6 - 1.0 / 1e-2) / (2 * c * 0.2) + (1.0 - depth) / (c * 1e-3), 1e-6 * g.graded);
}
