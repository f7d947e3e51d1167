// The relaxation's internals (relax.cpp), declared here so the tests can reach them: how each
// vertex of a layer moves (the plan) and the Laplacian preconditioner of its L-BFGS.
#pragma once

#include "turbo/relax.h"

#include "parallel.h"

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <utility>
#include <vector>

namespace turbo::detail {

// How a vertex moves: not at all, freely (two variables), with its periodic partner (the lower
// one of the pair carries the variables), or along its line (one variable).
enum class Move { fixed, free, follows, slides };

struct Plan {
    std::vector<std::array<int, 3>> tri;
    std::vector<Move> move;
    std::vector<int> var;                  // free / slides: its first variable; follows: the lower partner
    std::vector<std::array<int, 2>> line;  // slides: its two neighbours on the line
    int variables = 0;
    std::vector<std::array<int, 3>> rib;  // (a, v, b): a moving lower-rib node v and its rib neighbours
    std::vector<int> movers;              // the vertices that are not fixed, ascending
    std::vector<int> followers;           // the movers that follow a partner, ascending
};

/// The plan of every layer of \p stack (the same topology and roles on each).
Plan make_plan(const LayerStack& stack, const RelaxOptions& options);

// The preconditioner P of the relaxation's L-BFGS (its first inverse Hessian is gamma P^-1):
// the graph Laplacian of the layer's free nodes in the scaled variables, the same for x and y.
// A periodic pair is one node; sliding and fixed nodes bound it (Dirichlet), and a sliding
// variable gets its own diagonal. P^-1 spreads a node's gradient over the whole region around
// it (the Laplacian's Green's function), so a step moves a stretched region as a whole instead
// of one ring of nodes per iteration: without it, the iterations needed grow with the layer's
// node count. It depends on the topology and the node roles only, so one factorisation (sparse
// LDL^T, AMD order) serves every layer. The factor's entries below \p drop in magnitude (of a
// unit lower triangle) are left out: L' D L'^T is still positive definite, so still a valid first
// inverse Hessian, and on large layers the factor is half as large (RelaxOptions::drop).
class Preconditioner {
public:
    /// A small multiple of the degree on the diagonal keeps P definite whatever bounds it.
    static constexpr double shift = 1e-3;

    Preconditioner(const Plan& p, const TriMesh& m, double drop);
    // d = P^-1 d; \p work is scratch space. With a helper, x and y are solved on two threads;
    // each component's arithmetic is the same as in the interleaved solve.
    void apply(Eigen::VectorXd& d, std::vector<double>& work, Assist& team) const;

private:
    // One component (x or y) of the solve above, in place in \p y (nf entries, rows in
    // elimination order).
    void solve_component(double* y) const;

    std::vector<int> var_;            // per row: the node's x variable (y follows)
    std::vector<double> inv_d_;       // 1 / D
    std::vector<std::size_t> start_;  // per column of L: its first entry below the diagonal
    std::vector<int> below_;          // the entries' rows
    std::vector<double> value_;
    std::vector<std::pair<int, double>> slides_;  // sliding variables and 1 / their diagonal
};

}  // namespace turbo::detail
