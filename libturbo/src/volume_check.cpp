// The exact validity certificate of a volume mesh: every corner tetrahedron's orientation,
// decided in doubles where that is certain and else by CGAL's filtered exact predicate, and the
// twist along every vertical edge (the second and last file that includes CGAL).

#include "turbo/volume_mesh.h"

#include "parallel.h"
#include "turbo/error.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Exact_rational.h>
#include <CGAL/Interval_nt.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <sstream>

namespace turbo {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

// Every difference is 0 or of a magnitude in [2^-250, 2^250], so that no product in a triple
// product of them underflows or overflows (no intermediate leaves [2^-854, 2^752]); false also
// for NaN and infinities. Where true, the error bounds below hold. (A computed difference of 0
// is exact under IEEE gradual underflow, which the build keeps: no flush-to-zero.)
bool in_safe_range(std::initializer_list<const Vec3*> ds) {
    for (const Vec3* d : ds)
        for (int i = 0; i < 3; ++i) {
            const double a = std::abs((*d)[i]);
            if (!(a == 0.0 || (a >= 0x1p-250 && a <= 0x1p250))) return false;
        }
    return true;
}
// The triple product [a, b, c] in doubles, and its permanent (the sum of its six terms'
// magnitudes), which bounds its rounding error.
double triple_d(const Vec3& a, const Vec3& b, const Vec3& c) {
    return a.x() * (b.y() * c.z() - b.z() * c.y()) - a.y() * (b.x() * c.z() - b.z() * c.x()) +
           a.z() * (b.x() * c.y() - b.y() * c.x());
}
double permanent(const Vec3& a, const Vec3& b, const Vec3& c) {
    return std::abs(a.x()) * (std::abs(b.y() * c.z()) + std::abs(b.z() * c.y())) +
           std::abs(a.y()) * (std::abs(b.x() * c.z()) + std::abs(b.z() * c.x())) +
           std::abs(a.z()) * (std::abs(b.x() * c.y()) + std::abs(b.y() * c.x()));
}

// orient(p, q, r, s) > 0: det(q - p, r - p, s - p) > 0, decided exactly. First in plain doubles:
// the computed determinant of the rounded differences is within 8u of its permanent (u = 2^-53;
// Shewchuk's orient3d bound, 7u, with a margin), so beyond 16u it has its sign; else (and
// outside the safe range) CGAL's filtered exact predicate decides. Nearly every corner of a mesh
// is decided in doubles, without a copy of the points.
struct Exact {
    const std::vector<Vec3>& X;
    bool positive(NodeId p, NodeId q, NodeId r, NodeId s) const {
        const Vec3& P = X[static_cast<std::size_t>(p)];
        const Vec3 a = X[static_cast<std::size_t>(q)] - P, b = X[static_cast<std::size_t>(r)] - P,
                   c = X[static_cast<std::size_t>(s)] - P;
        if (in_safe_range({&a, &b, &c})) {
            const double det = triple_d(a, b, c), bound = 16.0 * 0x1p-53 * permanent(a, b, c);
            if (det > bound) return true;
            if (det < -bound) return false;
        }
        auto pt = [&](NodeId i) {
            const Vec3& v = X[static_cast<std::size_t>(i)];
            return K::Point_3(v.x(), v.y(), v.z());
        };
        return CGAL::orientation(pt(p), pt(q), pt(r), pt(s)) == CGAL::POSITIVE;
    }
};

// The Jacobian of the linear prism map x(u, v, w) (u, v on the triangle, w from bottom to top)
// is linear in (u, v) for a fixed w, so it is positive everywhere if and only if it is positive
// along the three vertical edges. Along the edge at bottom corner i it is the quadratic
//   q(w) = q0 (1 - w)^2 + S w (1 - w) + q1 w^2,
// q0 = [b1, b2, h], q1 = [t1, t2, h], S = [b1, t2, h] + [t1, b2, h], with b1, b2 the bottom
// edges from corner i, t1, t2 the top ones, h the vertical edge ([.,.,.] the triple product).
// q0 and q1 are the corner tetrahedra; S carries the twist of the two quad faces at the edge.
// q > 0 on [0, 1] iff q0 > 0, q1 > 0 and (S > 0 or S^2 < 4 q0 q1). `edge_ok` decides the last
// part in interval arithmetic and, where that is uncertain, in exact rationals.
template <class NT>
struct V3 {
    NT x, y, z;
};
template <class NT>
V3<NT> sub(const Vec3& a, const Vec3& b) {
    return {NT(a.x()) - NT(b.x()), NT(a.y()) - NT(b.y()), NT(a.z()) - NT(b.z())};
}
template <class NT>
NT triple(const V3<NT>& a, const V3<NT>& b, const V3<NT>& c) {
    return a.x * (b.y * c.z - b.z * c.y) - a.y * (b.x * c.z - b.z * c.x) + a.z * (b.x * c.y - b.y * c.x);
}
// +1 if the edge's Jacobian is certainly positive between the corners, -1 if not, 0 unknown
// (interval arithmetic only). Corners assumed positive.
template <class NT>
int edge_sign(const Vec3& B0, const Vec3& B1, const Vec3& B2, const Vec3& T0, const Vec3& T1, const Vec3& T2) {
    const V3<NT> b1 = sub<NT>(B1, B0), b2 = sub<NT>(B2, B0), t1 = sub<NT>(T1, T0), t2 = sub<NT>(T2, T0),
                 h = sub<NT>(T0, B0);
    const NT q0 = triple(b1, b2, h), q1 = triple(t1, t2, h);
    const NT S = triple(b1, t2, h) + triple(t1, b2, h);
    const auto s_pos = S > NT(0);
    if (CGAL::is_certain(s_pos) && CGAL::get_certain(s_pos)) return 1;
    const auto disc = S * S < NT(4) * q0 * q1;
    if (!CGAL::is_certain(s_pos) || !CGAL::is_certain(disc)) return 0;
    return CGAL::get_certain(disc) ? 1 : -1;
}
template <>
int edge_sign<CGAL::Exact_rational>(const Vec3& B0, const Vec3& B1, const Vec3& B2, const Vec3& T0, const Vec3& T1,
                                    const Vec3& T2) {
    using Q = CGAL::Exact_rational;
    const V3<Q> b1 = sub<Q>(B1, B0), b2 = sub<Q>(B2, B0), t1 = sub<Q>(T1, T0), t2 = sub<Q>(T2, T0), h = sub<Q>(T0, B0);
    const Q q0 = triple(b1, b2, h), q1 = triple(t1, t2, h);
    const Q S = triple(b1, t2, h) + triple(t1, b2, h);
    return (S > 0 || S * S < 4 * q0 * q1) ? 1 : -1;
}
// S > 0 certainly, decided in plain doubles: each computed triple product of rounded coordinate
// differences is within about 8u of its permanent (the sum of its six terms' magnitudes; u =
// 2^-53: Shewchuk's orient3d bound, 7u, plus the triple's own last addition), so 16u of the two
// permanents covers both triples, the sum and the permanents' own rounding, with a margin of
// two. That holds only where no product underflows or overflows: every difference is 0 or of a
// magnitude in [2^-250, 2^250] (then no intermediate leaves [2^-854, 2^752]), else (and for NaN
// or infinities) false: not decided here. Nearly every cell of a mesh is decided here, without
// the rounding-mode switch of interval arithmetic.
bool surely_untwisted(const Vec3& B0, const Vec3& B1, const Vec3& B2, const Vec3& T0, const Vec3& T1, const Vec3& T2) {
    const Vec3 b1 = B1 - B0, b2 = B2 - B0, t1 = T1 - T0, t2 = T2 - T0, h = T0 - B0;
    if (!in_safe_range({&b1, &b2, &t1, &t2, &h})) return false;
    const double S = triple_d(b1, t2, h) + triple_d(t1, b2, h);
    const double bound = 16.0 * 0x1p-53 * (permanent(b1, t2, h) + permanent(t1, b2, h));
    return S > bound;
}

bool edge_ok(const Vec3& B0, const Vec3& B1, const Vec3& B2, const Vec3& T0, const Vec3& T1, const Vec3& T2) {
    if (surely_untwisted(B0, B1, B2, T0, T1, T2)) return true;
    int s;
    {
        CGAL::Protect_FPU_rounding<true> guard;
        s = edge_sign<CGAL::Interval_nt_advanced>(B0, B1, B2, T0, T1, T2);
    }
    if (s == 0) s = edge_sign<CGAL::Exact_rational>(B0, B1, B2, T0, T1, T2);
    return s > 0;
}

double tet_volume(const std::vector<Vec3>& X, NodeId a, NodeId b, NodeId c, NodeId d) {
    const Vec3& p = X[static_cast<std::size_t>(a)];
    return (X[static_cast<std::size_t>(b)] - p)
               .cross(X[static_cast<std::size_t>(c)] - p)
               .dot(X[static_cast<std::size_t>(d)] - p) /
           6.0;
}

// The first failing test of one cell: the corner (node index in the cell) and what failed, or
// corner -1. `tested` counts the predicates.
struct Failure {
    int corner = -1;
    const char* what = "";
};

Failure check_cell(const Exact& e, const std::vector<Vec3>& X, CellType type, const NodeId* n, std::size_t& tested) {
    Failure f;
    auto test = [&](int corner, const char* what, NodeId p, NodeId q, NodeId r, NodeId s) {
        ++tested;
        if (f.corner < 0 && !e.positive(p, q, r, s)) f = {corner, what};
    };
    switch (type) {
        case CellType::tet:
            test(0, "corner", n[0], n[1], n[2], n[3]);
            break;
        case CellType::prism: {
            // Corners: bottom (i, i+1, i-1, i'), top (i', (i-1)', (i+1)', i).
            for (int i = 0; i < 3; ++i) {
                const int a = (i + 1) % 3, b = (i + 2) % 3;
                test(i, "corner", n[i], n[a], n[b], n[i + 3]);
                test(i + 3, "corner", n[i + 3], n[b + 3], n[a + 3], n[i]);
            }
            // Along each vertical edge (the twist of its two quad faces).
            for (int i = 0; i < 3 && f.corner < 0; ++i) {
                const int a = (i + 1) % 3, b = (i + 2) % 3;
                auto P = [&](int j) -> const Vec3& { return X[static_cast<std::size_t>(n[j])]; };
                ++tested;
                if (!edge_ok(P(i), P(a), P(b), P(i + 3), P(a + 3), P(b + 3)))
                    f = {i, "twisted side faces along the vertical edge"};
            }
            break;
        }
        case CellType::hex:
            for (int i = 0; i < 4; ++i) {
                const int a = (i + 1) % 4, b = (i + 3) % 4;
                test(i, "corner", n[i], n[a], n[b], n[i + 4]);
                test(i + 4, "corner", n[i + 4], n[b + 4], n[a + 4], n[i]);
            }
            // Along each vertical edge the trilinear Jacobian is the same quadratic as a prism's.
            for (int i = 0; i < 4 && f.corner < 0; ++i) {
                const int a = (i + 1) % 4, b = (i + 3) % 4;
                auto P = [&](int j) -> const Vec3& { return X[static_cast<std::size_t>(n[j])]; };
                ++tested;
                if (!edge_ok(P(i), P(a), P(b), P(i + 4), P(a + 4), P(b + 4)))
                    f = {i, "twisted side faces along the vertical edge"};
            }
            break;
    }
    return f;
}

}  // namespace

double cell_volume(const VolumeMesh& vm, const CellBlock& b, std::size_t c) {
    const NodeId* n = b.nodes.data() + c * static_cast<std::size_t>(b.nodes_per_cell());
    const auto& X = vm.nodes;
    auto prism = [&](NodeId a, NodeId bb, NodeId cc, NodeId a1, NodeId b1, NodeId c1) {
        return tet_volume(X, a, bb, cc, c1) + tet_volume(X, a, bb, c1, b1) + tet_volume(X, a, b1, c1, a1);
    };
    switch (b.type) {
        case CellType::tet:
            return tet_volume(X, n[0], n[1], n[2], n[3]);
        case CellType::prism:
            return prism(n[0], n[1], n[2], n[3], n[4], n[5]);
        case CellType::hex:
            return prism(n[0], n[1], n[2], n[4], n[5], n[6]) + prism(n[0], n[2], n[3], n[4], n[6], n[7]);
    }
    return 0.0;
}

std::string VolumeCheck::describe() const {
    std::ostringstream os;
    if (invalid_cells > 0) {
        const char* type = first_type == CellType::hex     ? "hexahedron"
                           : first_type == CellType::prism ? "prism"
                                                           : "tetrahedron";
        os << invalid_cells << " of " << cells << " cells are not right-handed; the first: " << type << " "
           << first_cell;
        if (first_layer >= 0) os << " between layers " << first_layer << " and " << first_layer + 1;
        os << ", " << first_what << " at its corner " << first_corner << " (node " << first_node << ")";
    } else if (max_periodic_error > 1e-12) {
        os << "the periodic surfaces do not match: a node pair is off by " << max_periodic_error
           << " of the passage's size (more than 1e-12)";
    }
    return os.str();
}

VolumeCheck check_volume(const VolumeMesh& vm, int threads) {
    const Exact e{vm.nodes};
    VolumeCheck r;
    r.min_volume = std::numeric_limits<double>::infinity();
    r.max_volume = -r.min_volume;
    for (const CellBlock& b : vm.cells) {
        r.cells += b.size();
        // Chunks checked in parallel, merged in order.
        const std::size_t chunk = 1 << 14;
        const int nchunks = static_cast<int>((b.size() + chunk - 1) / chunk);
        struct Part {
            std::size_t invalid = 0, tested = 0, first = 0;
            Failure fail;
            double vmin = std::numeric_limits<double>::infinity(), vmax = -std::numeric_limits<double>::infinity();
        };
        std::vector<Part> parts(static_cast<std::size_t>(nchunks));
        detail::parallel_for(nchunks, threads, [&](int c) {
            Part& p = parts[static_cast<std::size_t>(c)];
            const std::size_t end = std::min(b.size(), (static_cast<std::size_t>(c) + 1) * chunk);
            for (std::size_t i = static_cast<std::size_t>(c) * chunk; i < end; ++i) {
                const Failure f = check_cell(
                    e, vm.nodes, b.type, b.nodes.data() + i * static_cast<std::size_t>(b.nodes_per_cell()), p.tested);
                if (f.corner >= 0 && p.invalid++ == 0) {
                    p.first = i;
                    p.fail = f;
                }
                const double v = cell_volume(vm, b, i);
                p.vmin = std::min(p.vmin, v);
                p.vmax = std::max(p.vmax, v);
            }
        });
        for (const Part& p : parts) {
            if (p.invalid > 0 && r.invalid_cells == 0) {
                r.first_type = b.type;
                r.first_cell = p.first;
                r.first_layer = b.layer[p.first];
                r.first_corner = p.fail.corner;
                r.first_node = b.nodes[p.first * static_cast<std::size_t>(b.nodes_per_cell()) +
                                       static_cast<std::size_t>(p.fail.corner)];
                r.first_what = p.fail.what;
            }
            r.invalid_cells += p.invalid;
            r.predicates += p.tested;
            r.min_volume = std::min(r.min_volume, p.vmin);
            r.max_volume = std::max(r.max_volume, p.vmax);
        }
    }
    // Periodic pairs, relative to the passage's bounding box diagonal.
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const Vec3& p : vm.nodes) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    const double size = vm.nodes.empty() ? 1.0 : std::max((hi - lo).norm(), std::numeric_limits<double>::min());
    for (const auto& [a, b] : vm.periodic) {
        const double d =
            (vm.periodic_image(vm.nodes[static_cast<std::size_t>(a)]) - vm.nodes[static_cast<std::size_t>(b)]).norm() /
            size;
        if (!(d <= r.max_periodic_error)) r.max_periodic_error = d;  // a NaN stays (and fails)
    }
    r.periodic_pairs = vm.periodic.size();
    return r;
}

VolumeCheck certify_volume(const VolumeMesh& vm, int threads) {
    VolumeCheck r = check_volume(vm, threads);
    if (!r.valid()) throw MeshingError(r.describe());
    return r;
}

}  // namespace turbo
