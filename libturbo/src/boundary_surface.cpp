// The closed boundary surface of a passage, from its volume mesh's patches, and its check.

#include "turbo/boundary_surface.h"

#include "turbo/error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <tuple>
#include <unordered_map>

namespace turbo {

Vec3 BoundarySurface::periodic_image(const Vec3& p) const { return periodic_map(kind, period, p); }

BoundarySurface boundary_surface(const VolumeMesh& vm) {
    BoundarySurface s;
    s.kind = vm.kind;
    s.period = vm.period;
    // The nodes the patches use, in the volume mesh's order.
    std::vector<NodeId> index(vm.nodes.size(), -1);
    for (const PatchFaces& p : vm.patches) {
        for (NodeId n : p.triangles) index[static_cast<std::size_t>(n)] = 0;
        for (NodeId n : p.quads) index[static_cast<std::size_t>(n)] = 0;
    }
    for (std::size_t n = 0; n < index.size(); ++n)
        if (index[n] == 0) {
            index[n] = static_cast<NodeId>(s.nodes.size());
            s.nodes.push_back(vm.nodes[n]);
            s.volume_node.push_back(static_cast<NodeId>(n));
        }
    // A periodic_upper node's partner on periodic_lower (volume ids).
    std::unordered_map<NodeId, NodeId> lower_of;
    lower_of.reserve(vm.periodic.size());
    for (const auto& [lo, up] : vm.periodic) {
        lower_of.emplace(up, lo);
        if (index[static_cast<std::size_t>(lo)] >= 0 && index[static_cast<std::size_t>(up)] >= 0)
            s.periodic.emplace_back(index[static_cast<std::size_t>(lo)], index[static_cast<std::size_t>(up)]);
    }
    std::sort(s.periodic.begin(), s.periodic.end());
    auto add = [&](Patch p, NodeId a, NodeId b, NodeId c) {
        s.triangles.push_back({index[static_cast<std::size_t>(a)], index[static_cast<std::size_t>(b)],
                               index[static_cast<std::size_t>(c)]});
        s.patch.push_back(p);
    };
    for (int pi = 0; pi < patch_count; ++pi) {
        const Patch p = static_cast<Patch>(pi);
        const PatchFaces& f = vm.patches[static_cast<std::size_t>(pi)];
        for (std::size_t t = 0; t + 2 < f.triangles.size(); t += 3)
            add(p, f.triangles[t], f.triangles[t + 1], f.triangles[t + 2]);
        for (std::size_t q = 0; q + 3 < f.quads.size(); q += 4) {
            const NodeId* n = f.quads.data() + q;
            // Measured on periodic_lower's partners for periodic_upper (the map is rigid, so the
            // lengths agree up to round-off, and the ranking is then exactly the partner's).
            NodeId m[4];
            for (int k = 0; k < 4; ++k) {
                m[k] = n[k];
                if (p == Patch::periodic_upper) {
                    const auto it = lower_of.find(n[k]);
                    if (it == lower_of.end())
                        throw InvalidInputError("periodic_upper node " + std::to_string(n[k]) +
                                                " has no periodic partner");
                    m[k] = it->second;
                }
            }
            auto X = [&](int k) -> const Vec3& { return vm.nodes[static_cast<std::size_t>(m[k])]; };
            const double d02 = (X(2) - X(0)).squaredNorm(), d13 = (X(3) - X(1)).squaredNorm();
            const bool diagonal02 = d02 < d13 || (d02 == d13 && std::min(m[0], m[2]) < std::min(m[1], m[3]));
            if (diagonal02) {
                add(p, n[0], n[1], n[2]);
                add(p, n[0], n[2], n[3]);
            } else {
                add(p, n[0], n[1], n[3]);
                add(p, n[1], n[2], n[3]);
            }
        }
    }
    return s;
}

std::string SurfaceCheck::describe() const {
    std::ostringstream os;
    const char* sep = "";
    auto say = [&](std::size_t n, const char* what) {
        if (n == 0) return;
        os << sep << n << " " << what;
        sep = ", ";
    };
    say(open_edges, "open edges");
    say(nonmanifold_edges, "edges in more than two triangles");
    say(misoriented_edges, "edges whose triangles are oriented inconsistently");
    say(degenerate, "degenerate triangles");
    say(periodic_unmatched, "periodic triangles without their partner");
    if (!(enclosed_volume > 0.0)) {
        os << sep << "enclosed volume " << enclosed_volume << " (normals not outward)";
        sep = ", ";
    }
    if (!(max_periodic_error <= 1e-12))
        os << sep << "periodic nodes off by " << max_periodic_error << " of the passage's size";
    return os.str();
}

SurfaceCheck check_surface(const BoundarySurface& s) {
    // Indices in range first: what follows relies on them.
    const NodeId n = static_cast<NodeId>(s.nodes.size());
    if (s.patch.size() != s.triangles.size())
        throw InvalidInputError("the surface has " + std::to_string(s.triangles.size()) + " triangles but " +
                                std::to_string(s.patch.size()) + " patch entries");
    for (std::size_t t = 0; t < s.triangles.size(); ++t) {
        for (NodeId v : s.triangles[t])
            if (v < 0 || v >= n)
                throw InvalidInputError("surface triangle " + std::to_string(t) + " names node " + std::to_string(v) +
                                        " of " + std::to_string(n));
        if (static_cast<int>(s.patch[t]) < 0 || static_cast<int>(s.patch[t]) >= patch_count)
            throw InvalidInputError("surface triangle " + std::to_string(t) + " has no patch (" +
                                    std::to_string(static_cast<int>(s.patch[t])) + ")");
    }
    for (const auto& [a, b] : s.periodic)
        if (a < 0 || a >= n || b < 0 || b >= n)
            throw InvalidInputError("a periodic pair (" + std::to_string(a) + ", " + std::to_string(b) +
                                    ") names a node outside the surface's " + std::to_string(n));
    SurfaceCheck r;
    r.triangles = s.triangles.size();
    // Directed edges, sorted by their undirected key: each undirected edge must be run once each way.
    struct Half {
        NodeId lo, hi;
        bool forward;  // runs lo -> hi
    };
    std::vector<Half> half;
    half.reserve(3 * s.triangles.size());
    Vec3 centre = Vec3::Zero();
    for (const Vec3& p : s.nodes) centre += p;
    if (!s.nodes.empty()) centre /= static_cast<double>(s.nodes.size());
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const Vec3& p : s.nodes) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    const double size = s.nodes.empty() ? 1.0 : std::max((hi - lo).norm(), std::numeric_limits<double>::min());
    for (const auto& t : s.triangles) {
        const Vec3 a = s.nodes[static_cast<std::size_t>(t[0])] - centre,
                   b = s.nodes[static_cast<std::size_t>(t[1])] - centre,
                   c = s.nodes[static_cast<std::size_t>(t[2])] - centre;
        if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0] || (b - a).cross(c - a).norm() == 0.0) ++r.degenerate;
        r.enclosed_volume += a.dot(b.cross(c)) / 6.0;
        for (int k = 0; k < 3; ++k) {
            const NodeId u = t[static_cast<std::size_t>(k)], v = t[static_cast<std::size_t>((k + 1) % 3)];
            half.push_back({std::min(u, v), std::max(u, v), u < v});
        }
    }
    std::sort(half.begin(), half.end(), [](const Half& x, const Half& y) {
        return std::tie(x.lo, x.hi, x.forward) < std::tie(y.lo, y.hi, y.forward);
    });
    for (std::size_t i = 0; i < half.size();) {
        std::size_t j = i, fwd = 0;
        while (j < half.size() && half[j].lo == half[i].lo && half[j].hi == half[i].hi)
            fwd += half[j++].forward ? 1 : 0;
        const std::size_t uses = j - i;
        ++r.edges;
        if (uses == 1)
            ++r.open_edges;
        else if (uses > 2)
            ++r.nonmanifold_edges;
        else if (fwd != 1)
            ++r.misoriented_edges;
        i = j;
    }
    // Periodic faces: each lower triangle's image (its nodes' partners) is an upper triangle.
    std::unordered_map<NodeId, NodeId> upper_of;
    for (const auto& [a, b] : s.periodic) {
        upper_of.emplace(a, b);
        const double d =
            (s.periodic_image(s.nodes[static_cast<std::size_t>(a)]) - s.nodes[static_cast<std::size_t>(b)]).norm() /
            size;
        if (!(d <= r.max_periodic_error)) r.max_periodic_error = d;
    }
    std::vector<std::array<NodeId, 3>> images, uppers;
    for (std::size_t t = 0; t < s.triangles.size(); ++t) {
        std::array<NodeId, 3> tri = s.triangles[t];
        if (s.patch[t] == Patch::periodic_lower) {
            bool mapped = true;
            for (NodeId& n : tri) {
                const auto it = upper_of.find(n);
                if (it == upper_of.end()) {
                    mapped = false;
                    break;
                }
                n = it->second;
            }
            if (!mapped) {
                ++r.periodic_unmatched;
                continue;
            }
            std::sort(tri.begin(), tri.end());
            images.push_back(tri);
        } else if (s.patch[t] == Patch::periodic_upper) {
            std::sort(tri.begin(), tri.end());
            uppers.push_back(tri);
        }
    }
    std::sort(images.begin(), images.end());
    std::sort(uppers.begin(), uppers.end());
    std::vector<std::array<NodeId, 3>> odd;
    std::set_symmetric_difference(images.begin(), images.end(), uppers.begin(), uppers.end(), std::back_inserter(odd));
    r.periodic_unmatched += odd.size();
    return r;
}

}  // namespace turbo
