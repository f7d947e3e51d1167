#include "turbo/relax.h"

#include "turbo/error.h"
#include "turbo/quality.h"

#include "chosen_layers.h"
#include "parallel.h"
#include "relax_plan.h"

#include <Eigen/Core>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <optional>

namespace turbo {

namespace detail {

Plan make_plan(const LayerStack& st, const RelaxOptions& o) {
    const TriMesh& m = st.mesh();
    Plan p;
    const std::size_t n = m.n_vertices();
    p.tri.reserve(m.n_faces());
    for (const auto f : m.faces()) p.tri.push_back(face_vertices(m, f));
    p.move.assign(n, Move::fixed);
    p.var.assign(n, -1);
    p.line.assign(n, {-1, -1});
    for (const auto v : m.vertices()) {
        const auto i = static_cast<std::size_t>(v.idx());
        if (m.is_isolated(v)) continue;
        switch (st.role(v)) {
            case VertexRole::interior:
                if (!m.is_boundary(v)) p.move[i] = Move::free;
                break;
            case VertexRole::periodic_lower: {
                const int w = st.partner(v);
                if (!o.periodic || w < 0 || static_cast<std::size_t>(w) >= n) break;
                const OpenMesh::VertexHandle wh(w);
                if (st.role(wh) != VertexRole::periodic_upper || st.partner(wh) != v.idx() || m.is_isolated(wh)) break;
                p.move[i] = Move::free;
                p.move[static_cast<std::size_t>(w)] = Move::follows;
                p.var[static_cast<std::size_t>(w)] = v.idx();
                break;
            }
            case VertexRole::inlet:
            case VertexRole::outlet: {
                if (!o.slide) break;
                // Its neighbours along the boundary on the same line (or the line's corners).
                std::array<int, 2> ends{-1, -1};
                int found = 0;
                for (const auto h : m.voh_range(v)) {
                    if (!m.is_boundary(m.edge_handle(h))) continue;
                    const auto w = m.to_vertex_handle(h);
                    if (st.role(w) != st.role(v) && st.role(w) != VertexRole::corner) continue;
                    if (found < 2) ends[static_cast<std::size_t>(found)] = w.idx();
                    ++found;
                }
                if (found != 2) break;
                p.move[i] = Move::slides;
                p.line[i] = ends;
                break;
            }
            default:
                break;
        }
    }
    if (o.tuning.rib_turn > 0.0)
        for (const auto& r : lower_rib_nodes(st))
            if (p.move[static_cast<std::size_t>(r[1])] == Move::free) p.rib.push_back(r);
    for (std::size_t v = 0; v < n; ++v) {
        if (p.move[v] == Move::free) {
            p.var[v] = p.variables;
            p.variables += 2;
        } else if (p.move[v] == Move::slides) {
            p.var[v] = p.variables;
            p.variables += 1;
        }
        if (p.move[v] != Move::fixed) p.movers.push_back(static_cast<int>(v));
        if (p.move[v] == Move::follows) p.followers.push_back(static_cast<int>(v));
    }
    return p;
}

Preconditioner::Preconditioner(const Plan& p, const TriMesh& m, double drop) {
    const std::size_t n = p.move.size();
    std::vector<int> row(n, -1);
    std::vector<int> free_var;
    for (std::size_t v = 0; v < n; ++v)
        if (p.move[v] == Move::free) {
            row[v] = static_cast<int>(free_var.size());
            free_var.push_back(p.var[v]);
        }
    auto of = [&](int v) {
        const auto i = static_cast<std::size_t>(v);
        return p.move[i] == Move::follows ? row[static_cast<std::size_t>(p.var[i])] : row[i];
    };
    const auto nf = free_var.size();
    std::vector<double> degree(n, 0.0), diag(nf, 0.0);
    std::vector<Eigen::Triplet<double>> entries;
    for (const auto e : m.edges()) {
        const auto h = m.halfedge_handle(e, 0);
        const int a = m.from_vertex_handle(h).idx(), b = m.to_vertex_handle(h).idx();
        degree[static_cast<std::size_t>(a)] += 1.0;
        degree[static_cast<std::size_t>(b)] += 1.0;
        const int ra = of(a), rb = of(b);
        if (ra == rb) continue;  // a pair's own edge, or two bounding nodes
        if (ra >= 0) diag[static_cast<std::size_t>(ra)] += 1.0 + shift;
        if (rb >= 0) diag[static_cast<std::size_t>(rb)] += 1.0 + shift;
        if (ra >= 0 && rb >= 0) {
            entries.emplace_back(ra, rb, -1.0);
            entries.emplace_back(rb, ra, -1.0);
        }
    }
    for (std::size_t r = 0; r < nf; ++r) entries.emplace_back(static_cast<int>(r), static_cast<int>(r), diag[r]);
    for (std::size_t v = 0; v < n; ++v)
        if (p.move[v] == Move::slides) slides_.emplace_back(p.var[v], 1.0 / ((1.0 + shift) * std::max(degree[v], 1.0)));
    if (nf == 0) return;
    Eigen::SparseMatrix<double> k(static_cast<Eigen::Index>(nf), static_cast<Eigen::Index>(nf));
    k.setFromTriplets(entries.begin(), entries.end());
    const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> f(k);
    if (f.info() != Eigen::Success) throw MeshingError("relaxation: the preconditioner could not be factorised");
    // The factor in plain arrays, rows in elimination order: free node r is row perm[r].
    const auto& l = f.matrixL().nestedExpression();
    const auto& perm = f.permutationP().indices();
    var_.assign(nf, 0);
    for (std::size_t r = 0; r < nf; ++r)
        var_[static_cast<std::size_t>(perm[static_cast<Eigen::Index>(r)])] = free_var[r];
    inv_d_.resize(nf);
    for (std::size_t q = 0; q < nf; ++q) inv_d_[q] = 1.0 / f.vectorD()[static_cast<Eigen::Index>(q)];
    start_.assign(nf + 1, 0);
    for (Eigen::Index c = 0; c < l.outerSize(); ++c) {
        for (Eigen::SparseMatrix<double>::InnerIterator it(l, c); it; ++it)
            if (it.row() > c && !(std::abs(it.value()) < drop)) {
                below_.push_back(static_cast<int>(it.row()));
                value_.push_back(it.value());
            }
        start_[static_cast<std::size_t>(c) + 1] = below_.size();
    }
}

void Preconditioner::apply(Eigen::VectorXd& d, std::vector<double>& work, detail::Assist& team) const {
    const std::size_t nf = var_.size();
    work.resize(2 * nf);
    if (team.helped()) {
        // Gathered and scattered here, so the two threads share no cache line of d.
        double* x = work.data();
        double* y = x + nf;
        for (std::size_t q = 0; q < nf; ++q) {
            x[q] = d[var_[q]];
            y[q] = d[var_[q] + 1];
        }
        team.both([&](int c) { solve_component(c == 0 ? x : y); });
        for (std::size_t q = 0; q < nf; ++q) {
            d[var_[q]] = x[q];
            d[var_[q] + 1] = y[q];
        }
        for (const auto& [j, w] : slides_) d[j] *= w;
        return;
    }
    double* y = work.data();
    for (std::size_t q = 0; q < nf; ++q) {
        y[2 * q] = d[var_[q]];
        y[2 * q + 1] = d[var_[q] + 1];
    }
    for (std::size_t c = 0; c < nf; ++c) {  // L y' = y (unit lower, by columns)
        const double yx = y[2 * c], yy = y[2 * c + 1];
        for (std::size_t t = start_[c]; t < start_[c + 1]; ++t) {
            const auto r = static_cast<std::size_t>(below_[t]);
            y[2 * r] -= value_[t] * yx;
            y[2 * r + 1] -= value_[t] * yy;
        }
    }
    for (std::size_t q = 0; q < nf; ++q) {
        y[2 * q] *= inv_d_[q];
        y[2 * q + 1] *= inv_d_[q];
    }
    for (std::size_t c = nf; c-- > 0;) {  // L^T y' = y
        double yx = y[2 * c], yy = y[2 * c + 1];
        for (std::size_t t = start_[c]; t < start_[c + 1]; ++t) {
            const auto r = static_cast<std::size_t>(below_[t]);
            yx -= value_[t] * y[2 * r];
            yy -= value_[t] * y[2 * r + 1];
        }
        y[2 * c] = yx;
        y[2 * c + 1] = yy;
    }
    for (std::size_t q = 0; q < nf; ++q) {
        d[var_[q]] = y[2 * q];
        d[var_[q] + 1] = y[2 * q + 1];
    }
    for (const auto& [j, w] : slides_) d[j] *= w;
}

void Preconditioner::solve_component(double* y) const {
    const std::size_t nf = var_.size();
    for (std::size_t c = 0; c < nf; ++c) {
        const double yc = y[c];
        for (std::size_t t = start_[c]; t < start_[c + 1]; ++t) y[below_[t]] -= value_[t] * yc;
    }
    for (std::size_t q = 0; q < nf; ++q) y[q] *= inv_d_[q];
    for (std::size_t c = nf; c-- > 0;) {
        double yc = y[c];
        for (std::size_t t = start_[c]; t < start_[c + 1]; ++t) yc -= value_[t] * y[below_[t]];
        y[c] = yc;
    }
}

}  // namespace detail

namespace {

using detail::make_plan;
using detail::Move;
using detail::Plan;
using detail::Preconditioner;

// (m0 / tau)^p and its gradient for one layer, over the variables of the plan.
class LayerRelaxer {
public:
    LayerRelaxer(const Plan& plan, const Preconditioner* pc, std::vector<Vec2>& x, const RelaxOptions& o,
                 detail::Assist& team)
        : plan_(plan), pc_(pc), team_(team), x0_(x), x_(x), o_(o) {}

    // \p shift: per vertex, a displacement to start from (a neighbouring layer's result), used
    // if it inverts no triangle; on return, this layer's displacement (zero if not kept).
    RelaxReport run(std::vector<Vec2>& shift) {
        RelaxReport rep;
        const std::size_t n = x0_.size();
        rep.min_tau_before = rep.min_tau_after = min_tau(x0_);
        rep.variables = plan_.variables;
        if (!(rep.min_tau_before > 0.0) || plan_.variables == 0) return rep;
        prepare_lines(n);
        prepare_scale(n);
        prepare_rib();
        m0_ = rep.min_tau_before;
        rep.relaxed = true;
        y_ = x0_;
        for (auto& gv : gv_) gv.assign(n, Vec2::Zero());
        Eigen::VectorXd z = Eigen::VectorXd::Zero(plan_.variables), g(plan_.variables);
        double e = energy(z, &g);
        if (!std::isfinite(e)) return rep;
        if (!shift.empty()) inherit(shift, z, g, e, rep);
        shift.assign(n, Vec2::Zero());
        Descent(*this, z, g, e).run(rep);
        keep_if_better(z, shift, rep);
        return rep;
    }

private:
    // Per layer: the periodic offsets and the sliding lines from the points as they are.
    void prepare_lines(std::size_t n) {
        offset_.assign(n, Vec2::Zero());
        dir_.assign(n, Vec2::Zero());
        active_.assign(n, 1);
        for (int v : plan_.movers) {
            const auto i = static_cast<std::size_t>(v);
            if (plan_.move[i] == Move::follows) {
                offset_[i] = x0_[i] - x0_[static_cast<std::size_t>(plan_.var[i])];
            } else if (plan_.move[i] == Move::slides) {
                const Vec2 a = x0_[static_cast<std::size_t>(plan_.line[i][0])],
                           b = x0_[static_cast<std::size_t>(plan_.line[i][1])];
                const double len = (b - a).norm();
                // The node must lie on the line through its two line neighbours.
                if (!(len > 0.0) || std::abs(cross(b - a, x0_[i] - a)) > 1e-12 * len * len)
                    active_[i] = 0;
                else
                    dir_[i] = (b - a) / len;
            }
        }
    }

    // Each node's variables are in units of half its mean edge length (every edge of a
    // triangle adds its length once and counts twice at each end; a diagonal preconditioner:
    // E's curvature at a node goes as 1 / length^2, and the layer's triangles are graded).
    void prepare_scale(std::size_t n) {
        scale_.assign(n, 0.0);
        std::vector<int> count(n, 0);
        for (const auto& t : plan_.tri)
            for (int j = 0; j < 3; ++j) {
                const auto a = static_cast<std::size_t>(t[static_cast<std::size_t>(j)]);
                const auto b = static_cast<std::size_t>(t[static_cast<std::size_t>((j + 1) % 3)]);
                const double len = (x0_[b] - x0_[a]).norm();
                scale_[a] += len;
                scale_[b] += len;
                count[a] += 2;
                count[b] += 2;
            }
        for (std::size_t i = 0; i < n; ++i) scale_[i] = count[i] > 0 ? scale_[i] / count[i] : 0.0;
    }

    // The whole shift, else half of it, ... : the first that inverts nothing and lowers E
    // becomes the start (z, its gradient g and energy e).
    void inherit(const std::vector<Vec2>& shift, Eigen::VectorXd& z, Eigen::VectorXd& g, double& e, RelaxReport& rep) {
        const Eigen::VectorXd zs = start(shift);
        Eigen::VectorXd zt, gs(plan_.variables);
        for (double part = 1.0; part > 0.1; part *= 0.5) {
            zt = part * zs;
            const double es = energy(zt, &gs);
            if (std::isfinite(es) && es < e) {
                z.swap(zt);
                g.swap(gs);
                e = es;
                rep.inherited = part;
                break;
            }
        }
    }

    // The points of variables \p z, kept if they raise the layer's min tau; \p shift is then
    // their displacement.
    void keep_if_better(const Eigen::VectorXd& z, std::vector<Vec2>& shift, RelaxReport& rep) {
        std::vector<Vec2> y = x0_;
        place(z, y);
        const double after = min_tau(y);
        if (after > rep.min_tau_before) {
            for (int v : plan_.movers)
                shift[static_cast<std::size_t>(v)] = y[static_cast<std::size_t>(v)] - x0_[static_cast<std::size_t>(v)];
            x_ = std::move(y);
            rep.kept = true;
            rep.min_tau_after = after;
        }
    }

    // L-BFGS from z (its gradient g, energy e), preconditioned if the relaxer has a
    // preconditioner: z, g and e end at the last accepted step.
    class Descent {
    public:
        Descent(LayerRelaxer& r, Eigen::VectorXd& z, Eigen::VectorXd& g, double& e)
            : r_(r),
              z_(z),
              g_(g),
              e_(e),
              pc_(r.pc_ != nullptr),
              nv_(r.plan_.variables),
              recent_{e},
              d_(nv_),
              hq_(pc_ ? nv_ : 0),
              zn_(nv_),
              gn_(nv_) {
            if (pc_) {
                h_ = g_;
                r_.pc_->apply(h_, r_.work_, r_.team_);
                hn_.resize(nv_);
            }
        }

        void run(RelaxReport& rep) {
            for (int it = 0; it < r_.o_.iterations; ++it) {
                double slope = 0.0;
                if (!direction(slope)) break;
                if (!line_search(slope)) break;
                accept();
                ++rep.iterations;
                recent_.push_back(e_);
                if (recent_.size() > 11) recent_.pop_front();
                if (recent_.size() == 11 && recent_.front() - e_ <= r_.o_.tolerance * recent_.front()) break;
            }
        }

    private:
        // The correction pairs with their products s.y and y.y (computed once, at the push);
        // with the preconditioner P, also P^-1 y, and y.P^-1 y instead of y.y.
        struct Pair {
            Eigen::VectorXd s, y, py;
            double sy = 0.0, yy = 0.0;
        };

        // The vector work runs in two halves of the variables (on two threads once the
        // other chain is done; see detail::Assist): elementwise, and dot products as the sum of
        // the halves' (so the same whether or not they ran apart).
        template <class F>
        void halves(F&& f) {
            r_.team_.both([&](int part) {
                const Eigen::Index a = part == 0 ? 0 : nv_ / 2, len = part == 0 ? nv_ / 2 : nv_ - nv_ / 2;
                f(part, a, len);
            });
        }

        double dot(const Eigen::VectorXd& u, const Eigen::VectorXd& w) {
            double sum[2];
            halves([&](int part, Eigen::Index a, Eigen::Index len) {
                sum[part] = u.segment(a, len).dot(w.segment(a, len));
            });
            return sum[0] + sum[1];
        }

        // d = -P^-1 g (or -g), scaled to a first step of at most a tenth of the unit (a
        // twentieth of an edge); false if g = 0.
        bool steepest() {
            constexpr double edge = 1.0;
            double gmax[2];
            halves([&](int part, Eigen::Index a, Eigen::Index len) {
                d_.segment(a, len) = pc_ ? -h_.segment(a, len) : -g_.segment(a, len);
                gmax[part] = len > 0 ? d_.segment(a, len).cwiseAbs().maxCoeff() : 0.0;
            });
            const double m = std::max(gmax[0], gmax[1]);
            if (!(m > 0.0)) return false;
            halves([&](int, Eigen::Index a, Eigen::Index len) { d_.segment(a, len) *= 0.1 * edge / m; });
            return true;
        }

        // The step's direction d, by the L-BFGS two-loop recursion (H0 = gamma P^-1), and its
        // \p slope d.g; the steepest descent where that is not downhill (the memory starts
        // again). False if there is no direction to go.
        bool direction(double& slope) {
            halves([&](int, Eigen::Index a, Eigen::Index len) {
                d_.segment(a, len) = -g_.segment(a, len);
                if (pc_) hq_.segment(a, len) = -h_.segment(a, len);
            });
            alpha_.assign(pairs_.size(), 0.0);
            for (std::size_t j = pairs_.size(); j-- > 0;) {
                const Pair& q = pairs_[j];
                alpha_[j] = dot(q.s, d_) / q.sy;
                halves([&](int, Eigen::Index a, Eigen::Index len) {
                    d_.segment(a, len) -= alpha_[j] * q.y.segment(a, len);
                    if (pc_) hq_.segment(a, len) -= alpha_[j] * q.py.segment(a, len);
                });
            }
            if (pc_) d_.swap(hq_);
            bool moving = true;
            if (pairs_.empty()) {
                if (!steepest()) return false;
            } else {
                const double gamma = pairs_.back().sy / pairs_.back().yy;
                halves([&](int, Eigen::Index a, Eigen::Index len) { d_.segment(a, len) *= gamma; });
            }
            for (std::size_t j = 0; j < pairs_.size(); ++j) {
                const Pair& q = pairs_[j];
                const double c = alpha_[j] - dot(q.y, d_) / q.sy;
                halves([&](int, Eigen::Index a, Eigen::Index len) { d_.segment(a, len) += q.s.segment(a, len) * c; });
            }
            slope = dot(d_, g_);
            if (!(slope < 0.0)) {  // not a descent direction: start the memory again
                pairs_.clear();
                moving = steepest();
                if (moving) slope = dot(d_, g_);
            }
            return moving;
        }

        // Backtracking (Armijo) along d into zn, gn, en; an inverted triangle makes E infinite.
        // False if no step is accepted.
        bool line_search(double slope) {
            double step = 1.0;
            en_ = std::numeric_limits<double>::infinity();
            for (int halving = 0; halving < 30; ++halving, step *= 0.5) {
                halves([&](int, Eigen::Index a, Eigen::Index len) {
                    zn_.segment(a, len) = z_.segment(a, len) + step * d_.segment(a, len);
                });
                en_ = r_.energy(zn_, &gn_);
                if (std::isfinite(en_) && en_ <= e_ + 1e-4 * step * slope) break;
                en_ = std::numeric_limits<double>::infinity();
            }
            return std::isfinite(en_);
        }

        // The step taken: its correction pair into the memory (if curved upward), z, g, e moved on.
        void accept() {
            if (pc_) {
                halves([&](int, Eigen::Index a, Eigen::Index len) { hn_.segment(a, len) = gn_.segment(a, len); });
                r_.pc_->apply(hn_, r_.work_, r_.team_);
            }
            // The new pair reuses the storage of a dropped one.
            spare_.s.resize(nv_);
            spare_.y.resize(nv_);
            if (pc_) spare_.py.resize(nv_);
            double sy[2], yy[2];
            halves([&](int part, Eigen::Index a, Eigen::Index len) {
                auto ds = spare_.s.segment(a, len), dy = spare_.y.segment(a, len);
                ds = zn_.segment(a, len) - z_.segment(a, len);
                dy = gn_.segment(a, len) - g_.segment(a, len);
                sy[part] = ds.dot(dy);
                if (pc_) {
                    auto dpy = spare_.py.segment(a, len);
                    dpy = hn_.segment(a, len) - h_.segment(a, len);
                    yy[part] = dy.dot(dpy);
                } else {
                    yy[part] = dy.dot(dy);
                }
            });
            spare_.sy = sy[0] + sy[1];
            if (spare_.sy > 0.0) {
                spare_.yy = yy[0] + yy[1];
                pairs_.push_back(std::move(spare_));
                spare_ = Pair{};
                if (static_cast<int>(pairs_.size()) > r_.o_.tuning.history) {
                    spare_ = std::move(pairs_.front());
                    pairs_.pop_front();
                }
            }
            z_.swap(zn_);
            g_.swap(gn_);
            if (pc_) h_.swap(hn_);
            e_ = en_;
        }

        LayerRelaxer& r_;
        Eigen::VectorXd& z_;
        Eigen::VectorXd& g_;
        double& e_;
        const bool pc_;
        const Eigen::Index nv_;
        std::deque<Pair> pairs_;
        Pair spare_;
        std::vector<double> alpha_;
        std::deque<double> recent_;
        Eigen::VectorXd h_, hn_;  // P^-1 g
        Eigen::VectorXd d_, hq_, zn_, gn_;
        double en_ = std::numeric_limits<double>::infinity();
    };

    double min_tau(const std::vector<Vec2>& x) const {
        double t = 1.0;
        for (const auto& f : plan_.tri)
            t = std::min(t, tau(x[static_cast<std::size_t>(f[0])], x[static_cast<std::size_t>(f[1])],
                                x[static_cast<std::size_t>(f[2])]));
        return t;
    }

    // The variables that move each node by \p shift (a sliding node by its part along the line).
    Eigen::VectorXd start(const std::vector<Vec2>& shift) const {
        Eigen::VectorXd z = Eigen::VectorXd::Zero(plan_.variables);
        for (int v : plan_.movers) {
            const auto i = static_cast<std::size_t>(v);
            const int j = plan_.var[i];
            if (!(scale_[i] > 0.0)) continue;
            if (plan_.move[i] == Move::free) {
                z[j] = shift[i].x() / scale_[i];
                z[j + 1] = shift[i].y() / scale_[i];
            } else if (plan_.move[i] == Move::slides && active_[i]) {
                z[j] = dir_[i].dot(shift[i]) / scale_[i];
            }
        }
        return z;
    }

    // The movers' positions for variables z (the others are as in x0).
    void place(const Eigen::VectorXd& z, std::vector<Vec2>& y) const {
        place_own(z, y, 0, plan_.movers.size());
        place_followers(y);
    }

    // The free and sliding nodes among movers [from, to).
    void place_own(const Eigen::VectorXd& z, std::vector<Vec2>& y, std::size_t from, std::size_t to) const {
        for (std::size_t m = from; m < to; ++m) {
            const auto i = static_cast<std::size_t>(plan_.movers[m]);
            const int j = plan_.var[i];
            switch (plan_.move[i]) {
                case Move::free:
                    y[i] = x0_[i] + scale_[i] * Vec2(z[j], z[j + 1]);
                    break;
                case Move::slides:
                    if (active_[i]) y[i] = x0_[i] + scale_[i] * z[j] * dir_[i];
                    break;
                default:
                    break;
            }
        }
    }

    // The periodic nodes that follow their lower partners (placed first).
    void place_followers(std::vector<Vec2>& y) const {
        for (int v : plan_.followers) {
            const auto i = static_cast<std::size_t>(v);
            if (plan_.move[i] == Move::follows) y[i] = y[static_cast<std::size_t>(plan_.var[i])] + offset_[i];
        }
    }

    // E(z) and its gradient; infinite (gradient unset) if a triangle is not positive. In two
    // halves (of the movers, then of the triangles, each half with its own gradient buffer, then
    // of the movers again), on two threads while a helper is there.
    double energy(const Eigen::VectorXd& z, Eigen::VectorXd* grad) {
        const std::size_t nm = plan_.movers.size(), nt = plan_.tri.size();
        team_.both([&](int part) { place_own(z, y_, part == 0 ? 0 : nm / 2, part == 0 ? nm / 2 : nm); });
        place_followers(y_);  // the fixed nodes' entries stay as run() copied them
        double e[2];
        bool ok[2];
        team_.both([&](int part) {
            e[part] = triangles(part == 0 ? 0 : nt / 2, part == 0 ? nt / 2 : nt, gv_[static_cast<std::size_t>(part)],
                                ok[part]);
        });
        if (!ok[0] || !ok[1]) return std::numeric_limits<double>::infinity();
        double rib = 0.0;
        if (!rib_terms(rib)) return std::numeric_limits<double>::infinity();
        if (grad) {
            grad->resize(plan_.variables);
            team_.both([&](int part) { gradient(*grad, part == 0 ? 0 : nm / 2, part == 0 ? nm / 2 : nm); });
            for (int v : plan_.followers) {  // onto their lower partners' variables
                const auto i = static_cast<std::size_t>(v), lower = static_cast<std::size_t>(plan_.var[i]);
                const Vec2 gi = gv_[0][i] + gv_[1][i];
                (*grad)[plan_.var[lower]] += scale_[lower] * gi.x();
                (*grad)[plan_.var[lower] + 1] += scale_[lower] * gi.y();
            }
        }
        return e[0] + e[1] + rib;
    }

    // Per rib node: cos of the turn it may reach, the cap: the limit (or its turn now, if more)
    // plus the slack.
    void prepare_rib() {
        rib_cos_.resize(plan_.rib.size());
        for (std::size_t r = 0; r < plan_.rib.size(); ++r) {
            const auto& t = plan_.rib[r];
            const double now = turning_deg(x0_[static_cast<std::size_t>(t[0])], x0_[static_cast<std::size_t>(t[1])],
                                           x0_[static_cast<std::size_t>(t[2])]);
            rib_cos_[r] =
                std::cos((std::max(now, o_.tuning.rib_turn) + o_.tuning.rib_slack) * std::numbers::pi / 180.0);
        }
    }

    // The rib's barrier terms (m0 / q)^p, q = (cos turn - cos cap) / (1 - cos cap), 1 for a
    // straight rib and 0 at the cap, added to \p e; their gradient into gv_[0]. False if a turn
    // reached its cap.
    bool rib_terms(double& e) {
        const int p = o_.tuning.power;
        for (std::size_t r = 0; r < plan_.rib.size(); ++r) {
            const auto ia = static_cast<std::size_t>(plan_.rib[r][0]), iv = static_cast<std::size_t>(plan_.rib[r][1]),
                       ib = static_cast<std::size_t>(plan_.rib[r][2]);
            const Vec2 u = y_[iv] - y_[ia], w = y_[ib] - y_[iv];
            const double lu = u.norm(), lw = w.norm();
            if (!(lu > 0.0) || !(lw > 0.0)) return false;
            const double c = u.dot(w) / (lu * lw), cap = rib_cos_[r], span = 1.0 - cap;
            const double q = (c - cap) / span;
            if (!(q > 0.0)) return false;
            const double ratio = m0_ / q;
            double term = 1.0;
            for (int i = 0; i < p; ++i) term *= ratio;
            e += term;
            // dc/du = (w / lw - c u / lu) / lu, dc/dw = (u / lu - c w / lw) / lw; d term = -p term dq / q.
            const Vec2 dcu = (w / lw - c * u / lu) / lu, dcw = (u / lu - c * w / lw) / lw;
            const double f = -p * term / (q * span);
            gv_[0][ia] -= f * dcu;
            gv_[0][iv] += f * (dcu - dcw);
            gv_[0][ib] += f * dcw;
        }
        return true;
    }

    // The sum of (m0 / tau)^p over triangles [from, to), their gradient by node in \p gv;
    // \p ok false (and the sum unset) if one is not positive.
    double triangles(std::size_t from, std::size_t to, std::vector<Vec2>& gv, bool& ok) const {
        std::fill(gv.begin(), gv.end(), Vec2::Zero());
        const double k = m0_ / (2.0 * std::numbers::sqrt3);  // r = m0 / tau = k S / cross
        const int p = o_.tuning.power;
        double e = 0.0;
        ok = false;
        for (std::size_t q = from; q < to; ++q) {
            const auto& t = plan_.tri[q];
            const auto i0 = static_cast<std::size_t>(t[0]), i1 = static_cast<std::size_t>(t[1]),
                       i2 = static_cast<std::size_t>(t[2]);
            const double ax = y_[i0].x(), ay = y_[i0].y(), bx = y_[i1].x(), by = y_[i1].y(), cx = y_[i2].x(),
                         cy = y_[i2].y();
            const double e12x = bx - ax, e12y = by - ay, e13x = cx - ax, e13y = cy - ay, e23x = cx - bx, e23y = cy - by;
            const double cr = e12x * e13y - e12y * e13x;
            if (!(cr > 0.0)) return e;
            const double S = e12x * e12x + e12y * e12y + e13x * e13x + e13y * e13y + e23x * e23x + e23y * e23y;
            const double inv = 1.0 / (cr * S), inv_cr = S * inv, inv_s = cr * inv;
            const double r = k * S * inv_cr;
            double rp;
            if (p == 16) {
                const double r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
                rp = r8 * r8;
            } else {
                rp = 1.0;
                double base = r;
                for (int pw = p; pw > 0; pw >>= 1) {
                    if (pw & 1) rp *= base;
                    base *= base;
                }
            }
            e += rp;
            // d(r^p) = p r^p (dS / S - dcross / cross).
            const double f = p * rp, fs = 2.0 * f * inv_s, fc = f * inv_cr;
            gv[i0] += Vec2(-fs * (e12x + e13x) - fc * (by - cy), -fs * (e12y + e13y) - fc * (cx - bx));
            gv[i1] += Vec2(fs * (e12x - e23x) - fc * e13y, fs * (e12y - e23y) + fc * e13x);
            gv[i2] += Vec2(fs * (e13x + e23x) + fc * e12y, fs * (e13y + e23y) - fc * e12x);
        }
        ok = true;
        return e;
    }

    // The gradient's entries of the free and sliding nodes among movers [from, to).
    void gradient(Eigen::VectorXd& grad, std::size_t from, std::size_t to) const {
        for (std::size_t m = from; m < to; ++m) {
            const auto i = static_cast<std::size_t>(plan_.movers[m]);
            const int j = plan_.var[i];
            const Vec2 gi = gv_[0][i] + gv_[1][i];
            switch (plan_.move[i]) {
                case Move::free:
                    grad[j] = scale_[i] * gi.x();
                    grad[j + 1] = scale_[i] * gi.y();
                    break;
                case Move::slides:
                    grad[j] = active_[i] ? scale_[i] * dir_[i].dot(gi) : 0.0;
                    break;
                default:
                    break;
            }
        }
    }

    const Plan& plan_;
    const Preconditioner* pc_;
    detail::Assist& team_;
    std::vector<double> work_;
    const std::vector<Vec2> x0_;
    std::vector<Vec2>& x_;
    const RelaxOptions& o_;
    double m0_ = 1.0;
    std::vector<Vec2> offset_, dir_, y_;
    std::array<std::vector<Vec2>, 2> gv_;  // the gradient by node of the two halves of the triangles
    std::vector<double> scale_;            // per vertex: its variables' unit
    std::vector<char> active_;
    std::vector<double> rib_cos_;  // per plan_.rib entry: cos of the turn it may reach
};

}  // namespace

std::vector<RelaxReport> relax_layers(LayerStack& st, const RelaxOptions& o) {
    validate(o);
    const int L = st.layer_count();
    if (L == 0) return {};
    const std::vector<char> chosen = detail::chosen_layers(st, o.layers);
    const Plan plan = make_plan(st, o);
    std::optional<Preconditioner> pc;
    if (o.tuning.precondition && std::find(chosen.begin(), chosen.end(), 1) != chosen.end())
        pc.emplace(plan, st.mesh(), o.tuning.drop);
    std::vector<RelaxReport> reps(static_cast<std::size_t>(L));
    for (int k = 0; k < L; ++k) reps[static_cast<std::size_t>(k)].layer = k;
    // Two chains outward from the source layer (the source layer starts the upper one): each
    // layer starts from its own points moved by the last relaxed layer's displacement, which
    // varies little from layer to layer, so the far layers inherit the work of the near ones.
    const int src = std::clamp(st.source_layer, 0, L - 1);
    std::vector<std::vector<int>> chains(2);
    for (int k = src; k < L; ++k)
        if (chosen[static_cast<std::size_t>(k)]) chains[0].push_back(k);
    for (int k = src - 1; k >= 0; --k)
        if (chosen[static_cast<std::size_t>(k)]) chains[1].push_back(k);
    auto relax = [&](int k, std::vector<Vec2>& shift, detail::Assist& team) {
        auto& xy = st.coordinates(k);
        std::vector<Vec2> x;
        x.reserve(xy.size());
        for (const auto& q : xy) x.emplace_back(q[0], q[1]);
        RelaxReport& r = reps[static_cast<std::size_t>(k)];
        r = LayerRelaxer(plan, pc ? &*pc : nullptr, x, o, team).run(shift);
        r.layer = k;
        if (r.kept)
            for (std::size_t i = 0; i < x.size(); ++i) xy[i] = OpenMesh::Vec2d(x[i].x(), x[i].y());
    };
    // A chain's worst layers among those that reached the iteration limit (RelaxOptions::tuning.again
    // of its layers), once more from their relaxed points; after the chain, so no other layer's
    // start changes.
    auto again = [&](const std::vector<int>& chain, detail::Assist& team) {
        if (o.iterations == 0) return;  // nothing reached a limit
        std::vector<int> capped;
        for (int k : chain) {
            const RelaxReport& r = reps[static_cast<std::size_t>(k)];
            if (r.kept && r.iterations >= o.iterations) capped.push_back(k);
        }
        std::stable_sort(capped.begin(), capped.end(), [&](int a, int b) {
            return reps[static_cast<std::size_t>(a)].min_tau_after < reps[static_cast<std::size_t>(b)].min_tau_after;
        });
        const auto want = static_cast<std::size_t>(std::ceil(o.tuning.again * static_cast<double>(chain.size())));
        if (capped.size() > want) capped.resize(want);
        for (int k : capped) {
            const RelaxReport first = reps[static_cast<std::size_t>(k)];
            std::vector<Vec2> none;  // from its own (relaxed) points
            relax(k, none, team);
            RelaxReport& r = reps[static_cast<std::size_t>(k)];
            r.iterations += first.iterations;
            r.inherited = first.inherited;
            r.min_tau_before = first.min_tau_before;
            r.again = true;
            if (!r.kept) {  // the first pass's points stay
                r.kept = true;
                r.min_tau_after = first.min_tau_after;
            }
        }
    };
    const std::vector<std::vector<int>> whole = chains;
    // The lower chain starts from the source layer's displacement: it waits for that one layer.
    std::vector<Vec2> from_source;
    if (!chains[0].empty() && chains[0].front() == src && !chains[1].empty()) {
        detail::Assist alone;  // never helped
        relax(src, from_source, alone);
        chains[0].erase(chains[0].begin());
    }
    // The chain done first lends its thread to the other (the layers' vector work, energy and
    // preconditioner in halves; the results are the same with or without the help), on layers
    // of RelaxOptions::tuning.help_from variables or more.
    std::array<detail::Assist, 2> team;
    detail::parallel_for(2, o.threads, [&](int c) {
        auto& mine = team[static_cast<std::size_t>(c)];
        {
            const detail::Assist::Owner owner(mine);  // finishes on any exit, so a helper leaves
            std::vector<Vec2> shift = from_source;
            for (int k : chains[static_cast<std::size_t>(c)]) relax(k, shift, mine);
            again(whole[static_cast<std::size_t>(c)], mine);
        }
        if (plan.variables >= o.tuning.help_from) team[static_cast<std::size_t>(1 - c)].help();
    });
    return reps;
}

}  // namespace turbo
