// The relaxation's internals (libturbo/src/relax_plan.h): the plan (how each vertex moves) and
// the Laplacian preconditioner of its L-BFGS, checked directly rather than through a relaxed
// layer: the exact factor solves the Laplacian, a dropped one stays positive definite, and the
// solve split over two threads gives the interleaved solve's bytes.
#include "../libturbo/src/relax_plan.h"

#include "turbo/map.h"
#include "turbo/preset.h"
#include "turbo/source.h"

#include <gtest/gtest.h>

#include <Eigen/Sparse>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <thread>

namespace turbo::detail {
namespace {

// rotor88's topology and roles (what the plan and the preconditioner read), on three layers.
const LayerStack& rotor() {
    static const LayerStack st = [] {
        SourceOptions so;
        so.layers = 3;
        LayerStack s = build_source(BladeSurface(generate_blade(preset("rotor88"))), so);
        map_layers(s, MapOptions{});
        return s;
    }();
    return st;
}

Eigen::VectorXd random_vector(int n, unsigned seed) {
    std::mt19937 gen(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Eigen::VectorXd d(n);
    for (int i = 0; i < n; ++i) d[i] = u(gen);
    return d;
}

// P^-1 d on one thread, and on two (the owner and a helper that joined).
Eigen::VectorXd solve(const Preconditioner& pc, Eigen::VectorXd d) {
    std::vector<double> work;
    Assist alone;
    pc.apply(d, work, alone);
    return d;
}
Eigen::VectorXd solve_helped(const Preconditioner& pc, Eigen::VectorXd d) {
    std::vector<double> work;
    Assist team;
    team.start();
    std::thread helper([&] { team.help(); });
    while (!team.helped()) std::this_thread::yield();
    pc.apply(d, work, team);
    team.finish();
    helper.join();
    return d;
}

TEST(RelaxPlan, EveryRoleMovesAsDocumented) {
    const LayerStack& st = rotor();
    const TriMesh& m = st.mesh();
    RelaxOptions o;
    const Plan p = make_plan(st, o);
    ASSERT_EQ(p.move.size(), m.n_vertices());
    EXPECT_EQ(p.tri.size(), m.n_faces());
    int variables = 0, free = 0, follows = 0, slides = 0;
    for (const auto v : m.vertices()) {
        const auto i = static_cast<std::size_t>(v.idx());
        switch (st.role(v)) {
            case VertexRole::interior:
                EXPECT_EQ(p.move[i], Move::free) << "vertex " << i;
                break;
            case VertexRole::periodic_lower:
                EXPECT_EQ(p.move[i], Move::free) << "vertex " << i;
                EXPECT_EQ(p.move[static_cast<std::size_t>(st.partner(v))], Move::follows);
                EXPECT_EQ(p.var[static_cast<std::size_t>(st.partner(v))], v.idx());  // the upper follows the lower
                break;
            case VertexRole::periodic_upper:
                EXPECT_EQ(p.move[i], Move::follows) << "vertex " << i;
                break;
            case VertexRole::inlet:
            case VertexRole::outlet:
                EXPECT_EQ(p.move[i], Move::slides) << "vertex " << i;
                for (const int w : p.line[i]) {
                    ASSERT_GE(w, 0);
                    const VertexRole r = st.role(OpenMesh::VertexHandle(w));
                    EXPECT_TRUE(r == st.role(v) || r == VertexRole::corner) << "vertex " << i << "'s line";
                }
                break;
            default:  // the O-grid's ring and the corners
                EXPECT_EQ(p.move[i], Move::fixed) << "vertex " << i;
        }
        if (p.move[i] == Move::free) {
            EXPECT_EQ(p.var[i], variables);
            variables += 2;
            ++free;
        } else if (p.move[i] == Move::slides) {
            EXPECT_EQ(p.var[i], variables);
            variables += 1;
            ++slides;
        }
        follows += p.move[i] == Move::follows;
    }
    EXPECT_EQ(p.variables, variables);
    EXPECT_GT(free, 0);
    EXPECT_GT(follows, 0);
    EXPECT_GT(slides, 0);
    EXPECT_EQ(p.followers.size(), static_cast<std::size_t>(follows));
    EXPECT_TRUE(std::is_sorted(p.movers.begin(), p.movers.end()));
    EXPECT_EQ(p.movers.size(), static_cast<std::size_t>(free + follows + slides));
    // Without periodic moves or sliding, those nodes stay where they are.
    o.periodic = false;
    o.slide = false;
    const Plan q = make_plan(st, o);
    for (const auto v : m.vertices()) {
        const auto i = static_cast<std::size_t>(v.idx());
        EXPECT_EQ(q.move[i], st.role(v) == VertexRole::interior ? Move::free : Move::fixed) << "vertex " << i;
    }
}

// With nothing dropped, P^-1 (K u) = u for the Laplacian K built here from its definition: per
// free node (a periodic pair is one) 1 + shift per edge to another row on the diagonal, -1 per
// edge to another free row; a sliding variable is divided by (1 + shift) times its degree.
TEST(Preconditioner, TheExactFactorSolvesTheLaplacian) {
    const LayerStack& st = rotor();
    const TriMesh& m = st.mesh();
    const Plan p = make_plan(st, RelaxOptions{});
    std::vector<int> row(m.n_vertices(), -1);
    int nf = 0;
    for (std::size_t v = 0; v < row.size(); ++v)
        if (p.move[v] == Move::free) row[v] = nf++;
    auto of = [&](int v) {
        const auto i = static_cast<std::size_t>(v);
        return p.move[i] == Move::follows ? row[static_cast<std::size_t>(p.var[i])] : row[i];
    };
    std::vector<Eigen::Triplet<double>> entries;
    for (const auto e : m.edges()) {
        const auto h = m.halfedge_handle(e, 0);
        const int ra = of(m.from_vertex_handle(h).idx()), rb = of(m.to_vertex_handle(h).idx());
        if (ra == rb) continue;
        for (const auto& [r, s] : {std::pair{ra, rb}, std::pair{rb, ra}})
            if (r >= 0) {
                entries.emplace_back(r, r, 1.0 + Preconditioner::shift);
                if (s >= 0) entries.emplace_back(r, s, -1.0);
            }
    }
    Eigen::SparseMatrix<double> k(nf, nf);
    k.setFromTriplets(entries.begin(), entries.end());  // duplicates summed
    const Eigen::VectorXd ux = random_vector(nf, 1), uy = random_vector(nf, 2);
    const Eigen::VectorXd bx = k * ux, by = k * uy;
    Eigen::VectorXd d = random_vector(p.variables, 3);  // the sliding variables keep theirs
    for (std::size_t v = 0; v < row.size(); ++v)
        if (row[v] >= 0) {
            d[p.var[v]] = bx[row[v]];
            d[p.var[v] + 1] = by[row[v]];
        }
    const Preconditioner pc(p, m, 0.0);
    const Eigen::VectorXd x = solve(pc, d);
    double err = 0.0;
    for (std::size_t v = 0; v < row.size(); ++v) {
        const auto vh = OpenMesh::VertexHandle(static_cast<int>(v));
        if (row[v] >= 0) {
            err = std::max({err, std::abs(x[p.var[v]] - ux[row[v]]), std::abs(x[p.var[v] + 1] - uy[row[v]])});
        } else if (p.move[v] == Move::slides) {
            const double w = 1.0 / ((1.0 + Preconditioner::shift) * std::max(1.0, static_cast<double>(m.valence(vh))));
            EXPECT_NEAR(x[p.var[v]], d[p.var[v]] * w, 1e-15) << "sliding vertex " << v;
        }
    }
    EXPECT_LT(err, 1e-9) << "P^-1 K u against u, largest difference";
}

// Entries dropped from the factor change P^-1 but keep it symmetric positive definite (it is
// L' D L'^T with the same D): d . P^-1 d > 0, and a . P^-1 b = b . P^-1 a.
TEST(Preconditioner, ADroppedFactorStaysSymmetricPositiveDefinite) {
    const LayerStack& st = rotor();
    const Plan p = make_plan(st, RelaxOptions{});
    const Preconditioner exact(p, st.mesh(), 0.0);
    for (const double drop : {1e-3, 0.05}) {
        const Preconditioner pc(p, st.mesh(), drop);
        bool differs = false;
        for (unsigned seed = 10; seed < 20; ++seed) {
            const Eigen::VectorXd a = random_vector(p.variables, seed), b = random_vector(p.variables, seed + 100);
            const Eigen::VectorXd pa = solve(pc, a), pb = solve(pc, b);
            EXPECT_GT(a.dot(pa), 0.0) << "drop " << drop;
            EXPECT_NEAR(a.dot(pb), b.dot(pa), 1e-9 * std::abs(a.dot(pb)) + 1e-12) << "drop " << drop;
            differs |= (solve(exact, a) - pa).norm() > 1e-6 * pa.norm();
        }
        EXPECT_TRUE(differs) << "drop " << drop << " left every entry in";
    }
}

// The helped solve (x on the owner, y on the helper) gives the interleaved solve's bytes.
TEST(Preconditioner, TwoThreadsGiveTheSameBytes) {
    const LayerStack& st = rotor();
    const Plan p = make_plan(st, RelaxOptions{});
    for (const double drop : {0.0, 1e-3}) {
        const Preconditioner pc(p, st.mesh(), drop);
        const Eigen::VectorXd d = random_vector(p.variables, 7);
        const Eigen::VectorXd one = solve(pc, d), two = solve_helped(pc, d);
        ASSERT_EQ(one.size(), two.size());
        EXPECT_EQ(std::memcmp(one.data(), two.data(), sizeof(double) * static_cast<std::size_t>(one.size())), 0)
            << "drop " << drop;
        EXPECT_GT((one - d).norm(), 0.0);  // it did something
    }
}

}  // namespace
}  // namespace turbo::detail
