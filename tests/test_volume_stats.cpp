// TurboGrid's mesh measures of volume_stats: face angles, edge length ratios and neighbours'
// volume ratios per cell kind, on single cells against their closed forms, at TurboGrid's limits,
// and on rotor88's hybrid mesh (its counts from the O-grid's size, the same for every thread count).

#include "rotor_stack.h"
#include "turbo/extrude.h"
#include "turbo/volume_stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

using namespace turbo;

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// A mesh of cells of one type on the given nodes (node ids in cell order).
VolumeMesh cells_of(CellType type, std::vector<Vec3> nodes, const std::vector<std::vector<NodeId>>& cells) {
    VolumeMesh m;
    m.nodes = std::move(nodes);
    CellBlock b;
    b.type = type;
    for (const auto& c : cells) {
        b.nodes.insert(b.nodes.end(), c.begin(), c.end());
        b.layer.push_back(0);
    }
    m.cells.push_back(b);
    return m;
}

// The box [x0, x1] x [0, y] x [0, z] as a hexahedron's eight corners (bottom z = 0 first).
std::vector<Vec3> box(double x0, double x1, double y = 1.0, double z = 1.0) {
    return {{x0, 0, 0}, {x1, 0, 0}, {x1, y, 0}, {x0, y, 0}, {x0, 0, z}, {x1, 0, z}, {x1, y, z}, {x0, y, z}};
}

// Boxes along x of the given lengths, unit in y and z, each sharing its x faces with its
// neighbours: the volume ratio of neighbours i and i + 1 is lengths[i + 1] / lengths[i] or its inverse.
VolumeMesh row_of_boxes(const std::vector<double>& lengths) {
    std::vector<Vec3> nodes;
    double x = 0.0;
    for (std::size_t i = 0; i <= lengths.size(); ++i) {
        for (const Vec3& p : {Vec3(x, 0, 0), Vec3(x, 1, 0), Vec3(x, 0, 1), Vec3(x, 1, 1)}) nodes.push_back(p);
        if (i < lengths.size()) x += lengths[i];
    }
    std::vector<std::vector<NodeId>> cells;
    for (NodeId i = 0; i < static_cast<NodeId>(lengths.size()); ++i) {
        const NodeId a = 4 * i, b = 4 * (i + 1);  // the planes x_i and x_{i+1}: (y, z) = 00, 10, 01, 11
        cells.push_back({a, b, b + 1, a + 1, a + 2, b + 2, b + 3, a + 3});
    }
    return cells_of(CellType::hex, nodes, cells);
}

}  // namespace

TEST(TurboGridMeasures, UnitCube) {
    const VolumeStats s = volume_stats(cells_of(CellType::hex, box(0, 1), {{0, 1, 2, 3, 4, 5, 6, 7}}));
    const CellKindQuality& q = s.hex;
    EXPECT_EQ(q.cells, 1u);
    EXPECT_DOUBLE_EQ(q.min_face_angle, 90.0);
    EXPECT_DOUBLE_EQ(q.max_face_angle, 90.0);
    EXPECT_EQ(q.max_edge_ratio, 1.0);
    EXPECT_EQ(q.max_off_wall_edge_ratio, 1.0);
    EXPECT_EQ(q.wall_cells, 0u);
    EXPECT_EQ(q.neighbour_pairs, 0u);
    EXPECT_EQ(q.max_volume_ratio, 0.0);
    EXPECT_EQ(q.p99_volume_ratio, 0.0);
    EXPECT_EQ(q.min_angle_not_ok + q.max_angle_not_ok + q.edge_ratio_not_ok + q.volume_ratio_not_ok, 0u);
    EXPECT_EQ(s.prism.cells, 0u);
    EXPECT_EQ(s.tet.cells, 0u);
    EXPECT_EQ(s.prism.min_face_angle, 0.0);  // no cells: zero
}

TEST(TurboGridMeasures, NeighboursOfVolumeOneAndEight) {
    // The unit cube and the box [1, 9] x [0, 1]^2 share the face x = 1.
    std::vector<Vec3> nodes = box(0, 1);
    for (const Vec3& p : {Vec3(9, 0, 0), Vec3(9, 1, 0), Vec3(9, 0, 1), Vec3(9, 1, 1)}) nodes.push_back(p);
    const VolumeStats s =
        volume_stats(cells_of(CellType::hex, nodes, {{0, 1, 2, 3, 4, 5, 6, 7}, {1, 8, 9, 2, 5, 10, 11, 6}}));
    const CellKindQuality& q = s.hex;
    EXPECT_EQ(q.neighbour_pairs, 1u);
    EXPECT_NEAR(q.max_volume_ratio, 8.0, 1e-12);
    EXPECT_NEAR(q.p99_volume_ratio, 8.0, 1e-12);
    EXPECT_EQ(q.volume_ratio_not_ok, 1u);  // over 5
    EXPECT_EQ(q.volume_ratio_bad, 0u);     // not over 20
    EXPECT_NEAR(q.max_edge_ratio, 8.0, 1e-12);
    EXPECT_DOUBLE_EQ(q.min_face_angle, 90.0);
}

TEST(TurboGridMeasures, VolumeRatioLimits) {
    auto ratio_counts = [](double length) {
        const CellKindQuality q = volume_stats(row_of_boxes({1.0, length})).hex;
        EXPECT_EQ(q.neighbour_pairs, 1u);
        EXPECT_NEAR(q.max_volume_ratio, length, 1e-12 * length);
        return std::vector<std::size_t>{q.volume_ratio_not_ok, q.volume_ratio_bad};
    };
    using Counts = std::vector<std::size_t>;
    EXPECT_EQ(ratio_counts(4.99), Counts({0, 0}));
    EXPECT_EQ(ratio_counts(5.01), Counts({1, 0}));
    EXPECT_EQ(ratio_counts(19.99), Counts({1, 0}));
    EXPECT_EQ(ratio_counts(20.01), Counts({1, 1}));
    // Either way round: the larger over the smaller.
    EXPECT_NEAR(volume_stats(row_of_boxes({3.0, 1.0})).hex.max_volume_ratio, 3.0, 1e-12);
}

TEST(TurboGridMeasures, PercentileIsTheNearestRank) {
    // 1, a_1, 1, a_2, ..., 1: each a_i = 1 + i has two neighbours of volume 1, so 200 pairs with
    // the ratios 2, 2, 3, 3, ..., 101, 101; the ceil(0.99 * 200) = 198th smallest is a_99 = 100.
    std::vector<double> lengths{1.0};
    for (int i = 1; i <= 100; ++i) lengths.insert(lengths.end(), {1.0 + i, 1.0});
    const CellKindQuality q = volume_stats(row_of_boxes(lengths)).hex;
    EXPECT_EQ(q.neighbour_pairs, 200u);
    EXPECT_NEAR(q.max_volume_ratio, 101.0, 1e-10);
    EXPECT_NEAR(q.p99_volume_ratio, 100.0, 1e-10);
    EXPECT_EQ(q.volume_ratio_not_ok, 2u * (101 - 5));  // a_i = 6 .. 101
    EXPECT_EQ(q.volume_ratio_bad, 2u * (101 - 20));    // a_i = 21 .. 101
}

TEST(TurboGridMeasures, ShearedHexahedron) {
    // The top shifted by t along x: the faces y = 0 and y = 1 are parallelograms with the angle
    // atan2(1, t) between the bottom edge and the slanted one.
    auto sheared = [](double t) {
        std::vector<Vec3> p = box(0, 1);
        for (int k = 4; k < 8; ++k) p[static_cast<std::size_t>(k)].x() += t;
        return volume_stats(cells_of(CellType::hex, p, {{0, 1, 2, 3, 4, 5, 6, 7}})).hex;
    };
    const double t = 0.5;
    const CellKindQuality q = sheared(t);
    EXPECT_NEAR(q.min_face_angle, std::atan2(1.0, t) * kDeg, 1e-12);
    EXPECT_NEAR(q.max_face_angle, 180.0 - std::atan2(1.0, t) * kDeg, 1e-12);
    EXPECT_NEAR(q.max_edge_ratio, std::sqrt(1 + t * t), 1e-12);
    EXPECT_EQ(q.min_angle_not_ok + q.max_angle_not_ok, 0u);
    // Around TurboGrid's limits: 15 deg (165 at the opposite corner) and 5 deg (175).
    auto counts = [&](double angle) {
        const CellKindQuality c = sheared(1.0 / std::tan(angle / kDeg));
        EXPECT_NEAR(c.min_face_angle, angle, 1e-9);
        EXPECT_NEAR(c.max_face_angle, 180.0 - angle, 1e-9);
        return std::vector<std::size_t>{c.min_angle_not_ok, c.min_angle_bad, c.max_angle_not_ok, c.max_angle_bad};
    };
    EXPECT_EQ(counts(15.01), std::vector<std::size_t>({0, 0, 0, 0}));
    EXPECT_EQ(counts(14.99), std::vector<std::size_t>({1, 0, 1, 0}));
    EXPECT_EQ(counts(5.01), std::vector<std::size_t>({1, 0, 1, 0}));
    EXPECT_EQ(counts(4.99), std::vector<std::size_t>({1, 1, 1, 1}));
}

TEST(TurboGridMeasures, PrismsAndTetrahedra) {
    const double h = std::sqrt(3.0) / 2;
    // The right prism over the unit equilateral triangle, height 2: the triangles' 60 deg, the
    // side faces' 90 deg; edges 1 and 2.
    const VolumeStats p = volume_stats(cells_of(
        CellType::prism, {{0, 0, 0}, {1, 0, 0}, {0.5, h, 0}, {0, 0, 2}, {1, 0, 2}, {0.5, h, 2}}, {{0, 1, 2, 3, 4, 5}}));
    EXPECT_EQ(p.prism.cells, 1u);
    EXPECT_NEAR(p.prism.min_face_angle, 60.0, 1e-12);
    EXPECT_NEAR(p.prism.max_face_angle, 90.0, 1e-12);
    EXPECT_NEAR(p.prism.max_edge_ratio, 2.0, 1e-12);
    EXPECT_EQ(p.hex.cells, 0u);
    // The regular tetrahedron: every face angle 60 deg.
    const VolumeStats t = volume_stats(cells_of(
        CellType::tet, {{0, 0, 0}, {1, 0, 0}, {0.5, h, 0}, {0.5, h / 3, std::sqrt(2.0 / 3.0)}}, {{0, 1, 2, 3}}));
    EXPECT_NEAR(t.tet.min_face_angle, 60.0, 1e-12);
    EXPECT_NEAR(t.tet.max_face_angle, 60.0, 1e-12);
    EXPECT_NEAR(t.tet.max_edge_ratio, 1.0, 1e-12);
}

TEST(TurboGridMeasures, HexPrismPairCountsForBoth) {
    // The unit cube and the prism (1, 0, 0), (2, 0, 0), (1, 1, 0) x z = 0 .. 1 on its face x = 1.
    VolumeMesh m = cells_of(CellType::hex, box(0, 1), {{0, 1, 2, 3, 4, 5, 6, 7}});
    m.nodes.push_back({2, 0, 0});
    m.nodes.push_back({2, 0, 1});
    CellBlock prisms;
    prisms.type = CellType::prism;
    prisms.nodes = {1, 8, 2, 5, 9, 6};
    prisms.layer = {0};
    m.cells.push_back(prisms);
    const VolumeStats s = volume_stats(m);
    EXPECT_EQ(s.hex.neighbour_pairs, 1u);
    EXPECT_EQ(s.prism.neighbour_pairs, 1u);
    EXPECT_NEAR(s.hex.max_volume_ratio, 2.0, 1e-12);
    EXPECT_NEAR(s.prism.max_volume_ratio, 2.0, 1e-12);
    EXPECT_NEAR(s.prism.min_face_angle, 45.0, 1e-12);
}

TEST(TurboGridMeasures, EdgeRatioLimitsAndWallCells) {
    // Boxes 1 x 1 x L: the edge ratio is L; the bottom face on the blade makes a wall cell.
    auto measured = [](double length, bool wall) {
        VolumeMesh m = cells_of(CellType::hex, box(0, 1, 1, length), {{0, 1, 2, 3, 4, 5, 6, 7}});
        if (wall) m.patches[static_cast<std::size_t>(Patch::blade)].quads = {0, 3, 2, 1};
        return volume_stats(m).hex;
    };
    EXPECT_EQ(measured(800, false).max_edge_ratio, 800.0);
    EXPECT_EQ(measured(800, false).edge_ratio_not_ok, 0u);  // OK up to 800
    EXPECT_EQ(measured(801, false).edge_ratio_not_ok, 1u);
    EXPECT_EQ(measured(801, false).edge_ratio_bad, 0u);
    EXPECT_EQ(measured(1000, false).edge_ratio_bad, 0u);
    EXPECT_EQ(measured(1001, false).edge_ratio_bad, 1u);
    const CellKindQuality off = measured(1001, false), at = measured(1001, true);
    EXPECT_EQ(off.wall_cells, 0u);
    EXPECT_EQ(off.max_off_wall_edge_ratio, 1001.0);
    EXPECT_EQ(off.wall_edge_ratio_bad, 0u);
    EXPECT_EQ(at.wall_cells, 1u);
    EXPECT_EQ(at.max_wall_edge_ratio, 1001.0);
    EXPECT_EQ(at.max_off_wall_edge_ratio, 0.0);
    EXPECT_EQ(at.wall_edge_ratio_not_ok, 1u);
    EXPECT_EQ(at.wall_edge_ratio_bad, 1u);
    EXPECT_EQ(at.edge_ratio_bad, 1u);  // the wall cells are counted in the kind's counts too
}

TEST(TurboGridMeasures, ThinTwistedHexahedraHaveTheirJacobiansVolume) {
    // A wall hexahedron of rotor88 at --ogrid 200x40 --first-cell 0.00002 --growth 1.1 --layers 81
    // (mm, from its node 0): 2.2 mm along the wall, 0.0032 mm off it, 12.5 mm along the span,
    // its side faces twisted by more than its height. Valid (every corner and vertical edge
    // positive), its trilinear Jacobian positive, but its split into six tetrahedra (cell_volume)
    // is negative. Its neighbour off the wall continues its four wall-normal edges once more.
    const std::vector<Vec3> a = {{0, 0, 0},
                                 {3.060867974e-2, 1.490756882, 1.623892154},
                                 {3.056183801e-2, 1.488389662, 1.626044844},
                                 {-4.994557434e-5, -2.347138815e-3, 2.174498753e-3},
                                 {12.51771215, 7.221066159e-1, 6.504953266e-1},
                                 {12.54605094, 2.168936830, 2.255000533},
                                 {12.54600586, 2.166548480, 2.257134387},
                                 {12.51766407, 7.197384686e-1, 6.526515137e-1}};
    std::vector<Vec3> nodes = a;
    for (int k : {3, 2, 6, 7}) {
        const int wall = k == 3 ? 0 : k == 2 ? 1 : k == 6 ? 5 : 4;
        nodes.push_back(2.0 * a[static_cast<std::size_t>(k)] - a[static_cast<std::size_t>(wall)]);
    }
    const VolumeMesh m = cells_of(CellType::hex, nodes, {{0, 1, 2, 3, 4, 5, 6, 7}, {3, 2, 9, 8, 7, 6, 10, 11}});
    ASSERT_TRUE(check_volume(m).valid()) << check_volume(m).describe();
    ASSERT_LT(cell_volume(m, m.cells[0], 0), 0.0);
    const CellKindQuality q = volume_stats(m).hex;
    EXPECT_EQ(q.neighbour_pairs, 1u);
    EXPECT_GE(q.max_volume_ratio, 1.0);
    EXPECT_LT(q.max_volume_ratio, 1.05);  // the same cell, nearly
}

TEST(TurboGridMeasures, Rotor88HybridMesh) {
    const LayerStack st = test::improved_rotor(11);
    const VolumeMesh vm = extrude(st);
    const VolumeStats s = volume_stats(vm, 2);
    const std::size_t L = static_cast<std::size_t>(st.layer_count() - 1), ni = static_cast<std::size_t>(st.ni()),
                      nj = static_cast<std::size_t>(st.nj());
    EXPECT_EQ(s.hex.cells, s.hexes);
    EXPECT_EQ(s.prism.cells, s.prisms);
    // The O-grid's first row is the wall; the ring's ni quad faces per layer are hex-prism pairs.
    EXPECT_EQ(s.hex.wall_cells, ni * L);
    EXPECT_EQ(s.prism.wall_cells, 0u);
    const std::size_t rings = ni * L;
    const std::size_t hex_hex = L * (ni * (nj - 2) + ni * (nj - 1)) + (L - 1) * ni * (nj - 1);
    EXPECT_EQ(s.hex.neighbour_pairs, hex_hex + rings);
    // Every interior face of the mesh is one pair (boundary faces are no pair).
    const std::size_t faces = s.triangle_faces + s.quad_faces - s.boundary_faces;
    EXPECT_EQ(s.hex.neighbour_pairs + s.prism.neighbour_pairs - rings, faces);
    for (const CellKindQuality* q : {&s.hex, &s.prism}) {
        EXPECT_GT(q->min_face_angle, 0.0);
        EXPECT_LT(q->min_face_angle, q->max_face_angle);
        EXPECT_LT(q->max_face_angle, 180.0);
        EXPECT_GE(q->max_volume_ratio, q->p99_volume_ratio);
        EXPECT_GE(q->p99_volume_ratio, 1.0);
        EXPECT_GT(q->max_edge_ratio, 1.0);
        EXPECT_EQ(q->max_edge_ratio, std::max(q->max_wall_edge_ratio, q->max_off_wall_edge_ratio));
    }
    // The same figures, to the last bit, on 1 and 3 threads.
    for (int threads : {1, 3}) {
        const VolumeStats t = volume_stats(vm, threads);
        for (auto [a, b] : {std::pair(&s.hex, &t.hex), {&s.prism, &t.prism}}) {
            EXPECT_EQ(a->min_face_angle, b->min_face_angle);
            EXPECT_EQ(a->max_face_angle, b->max_face_angle);
            EXPECT_EQ(a->min_angle_not_ok, b->min_angle_not_ok);
            EXPECT_EQ(a->max_angle_not_ok, b->max_angle_not_ok);
            EXPECT_EQ(a->max_edge_ratio, b->max_edge_ratio);
            EXPECT_EQ(a->max_wall_edge_ratio, b->max_wall_edge_ratio);
            EXPECT_EQ(a->edge_ratio_not_ok, b->edge_ratio_not_ok);
            EXPECT_EQ(a->neighbour_pairs, b->neighbour_pairs);
            EXPECT_EQ(a->max_volume_ratio, b->max_volume_ratio);
            EXPECT_EQ(a->p99_volume_ratio, b->p99_volume_ratio);
            EXPECT_EQ(a->volume_ratio_not_ok, b->volume_ratio_not_ok);
        }
        EXPECT_EQ(t.min_dihedral, s.min_dihedral);
        EXPECT_EQ(t.max_dihedral, s.max_dihedral);
        EXPECT_EQ(t.volume, s.volume);
    }
    // Split into tetrahedra: one kind, every interior face a pair.
    ExtrudeOptions o;
    o.tets = true;
    const VolumeStats tets = volume_stats(extrude(st, o), 2);
    EXPECT_EQ(tets.tet.cells, tets.tets);
    EXPECT_EQ(tets.tet.neighbour_pairs, tets.triangle_faces - tets.boundary_faces);
    EXPECT_GT(tets.tet.min_face_angle, 0.0);
}
