#include "turbo/refine.h"

#include "turbo/error.h"
#include "turbo/quality.h"

#include <algorithm>
#include <cmath>

namespace turbo {

double tube_min_tau(const LayerStack& st, OpenMesh::FaceHandle f) {
    double t = 1.0;
    for (int k = 0; k < st.layer_count(); ++k) {
        const auto c = face_corners(st, k, f);
        t = std::min(t, tau(c[0], c[1], c[2]));
    }
    return t;
}

RefineReport refine(LayerStack& st, const RefineOptions& o) {
    if (o.add < 0) throw InvalidInputError("node insertion: the count to add must not be negative");
    if (!(o.step_fraction > 0.0 && o.step_fraction <= 1.0))
        throw InvalidInputError("node insertion: the step fraction must lie in (0, 1]");
    const int L = st.layer_count();
    for (int k = 0; k < L; ++k)
        if (!st.layer(k).interior_set)
            throw InvalidInputError("layer " + std::to_string(k) + "'s interior nodes are unset: map the stack first");
    RefineReport rep;
    rep.converged = o.add == 0;
    auto overall = [&](double& min_tau, int& inverted) {
        min_tau = 1.0;
        inverted = 0;
        for (const auto& q : stack_quality(st)) {
            min_tau = std::min(min_tau, q.min_tau);
            inverted += q.inverted;
        }
    };
    int inverted = 0;
    overall(rep.min_tau_before, inverted);
    const int batch = std::max(1, static_cast<int>(std::ceil(o.step_fraction * o.add)));
    TriMesh& m = st.mesh();  // the mesh of st: assignments to st below keep this reference valid
    double current = rep.min_tau_before;
    std::size_t skip = 0;  // candidates passed over after a batch that did not help
    int failures = 0;
    while (rep.inserted < o.add && failures < o.max_failures) {
        const int want = std::min(batch, o.add - rep.inserted);
        std::vector<std::pair<double, int>> tubes;
        for (const auto f : m.faces()) tubes.emplace_back(tube_min_tau(st, f), f.idx());
        std::sort(tubes.begin(), tubes.end());
        RefineStep step;
        step.worst = tubes.empty() ? 0.0 : tubes.front().first;
        std::vector<char> touched(m.n_vertices(), 0);
        std::vector<OpenMesh::FaceHandle> chosen;
        std::size_t seen = 0;
        for (const auto& [t, idx] : tubes) {
            if (static_cast<int>(chosen.size()) == want) break;
            if (!(t > 0.0)) continue;  // a centroid split needs a positive triangle on every layer
            const OpenMesh::FaceHandle f(idx);
            bool free = true;
            for (const auto v : m.fv_range(f)) free &= !touched[static_cast<std::size_t>(v.idx())];
            if (!free) continue;
            if (seen++ < skip) continue;
            for (const auto v : m.fv_range(f)) touched[static_cast<std::size_t>(v.idx())] = 1;
            chosen.push_back(f);
        }
        if (chosen.empty()) break;  // nothing left to try
        const LayerStack before = st;
        for (const auto f : chosen) {
            std::vector<Vec2> at(static_cast<std::size_t>(L));
            for (int k = 0; k < L; ++k) {
                const auto c = face_corners(st, k, f);
                at[static_cast<std::size_t>(k)] = (c[0] + c[1] + c[2]) / 3.0;
            }
            const auto v = st.add_vertex(VertexRole::interior, at);
            m.split(f, v);
        }
        st.rebuild_topology();
        step.inserted = static_cast<int>(chosen.size());
        const ImproveReport ir = smooth_and_swap(st, o.improve);
        for (const auto& r : ir.rounds) step.swaps += r.swaps;
        step.rounds = static_cast<int>(ir.rounds.size());
        step.min_tau = ir.min_tau_after;
        if (ir.min_tau_after < current) {
            // The batch lowered the worst tube: undo it, try the next candidates.
            st = before;
            step.rejected = true;
            skip += chosen.size();
            ++failures;
        } else {
            current = ir.min_tau_after;
            rep.inserted += step.inserted;
            rep.converged = ir.converged;
            skip = 0;
        }
        rep.steps.push_back(step);
        if (o.on_step) o.on_step(rep.inserted, o.add);
    }
    overall(rep.min_tau_after, rep.inverted_after);
    return rep;
}

}  // namespace turbo
