// One of the two files that include CGAL (with volume_check.cpp): 2-D constrained Delaunay triangulation and refinement.
#include "source_mesh.h"

#include <type_traits>

#include "turbo/error.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_criteria_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Delaunay_mesher_no_edge_refinement_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <map>
#include <set>

namespace turbo::detail {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
struct Id {
    int v = 0;          // CGAL leaves a plain int info uninitialised
    bool ring = false;  // a vertex of the hole polygon (the O-grid ring)
};
using Vb0 = CGAL::Triangulation_vertex_base_with_info_2<Id, K>;
using Vb = CGAL::Delaunay_mesh_vertex_base_2<K, Vb0>;
using Fb = CGAL::Delaunay_mesh_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;
using Point = CDT::Point;

// Shape bound as in CGAL's Delaunay_mesh_size_criteria_2, but with a size that varies over
// the domain: a triangle is too big when its longest edge exceeds the size at its centroid.
class GradedCriteria : public CGAL::Delaunay_mesh_criteria_2<CDT> {
public:
    using Base = CGAL::Delaunay_mesh_criteria_2<CDT>;
    using SizeFn = std::function<double(const Vec2&)>;

    GradedCriteria(double aspect_bound, const SizeFn* size) : Base(aspect_bound), size_(size) {}

    struct Quality : public std::pair<double, double> {  // (squared min sine, size ratio)
        Quality() = default;
        Quality(double sine, double size) : std::pair<double, double>(sine, size) {}
        double sine() const { return first; }
        double size() const { return second; }
        bool operator<(const Quality& q) const {  // q1 < q2: q1 is refined first
            if (size() > 1) return q.size() > 1 ? size() > q.size() : true;
            if (q.size() > 1) return false;
            return sine() < q.sine();
        }
    };

    class Is_bad : public Base::Is_bad {
    public:
        Is_bad(double aspect_bound, const SizeFn* size, const K& traits)
            : Base::Is_bad(aspect_bound, traits), size_(size) {}

        CGAL::Mesh_2::Face_badness operator()(const Quality& q) const {
            if (q.size() > 1) return CGAL::Mesh_2::IMPERATIVELY_BAD;
            if (q.sine() < this->B) return CGAL::Mesh_2::BAD;
            return CGAL::Mesh_2::NOT_BAD;
        }

        CGAL::Mesh_2::Face_badness operator()(const CDT::Face_handle& fh, Quality& q) const {
            const Point& pa = fh->vertex(0)->point();
            const Point& pb = fh->vertex(1)->point();
            const Point& pc = fh->vertex(2)->point();
            const double a = CGAL::to_double(CGAL::squared_distance(pb, pc));
            const double b = CGAL::to_double(CGAL::squared_distance(pc, pa));
            const double c = CGAL::to_double(CGAL::squared_distance(pa, pb));
            double l[3] = {a, b, c};
            std::sort(l, l + 3);
            const double area = 2.0 * CGAL::to_double(CGAL::area(pa, pb, pc));
            const Vec2 centroid((pa.x() + pb.x() + pc.x()) / 3.0, (pa.y() + pb.y() + pc.y()) / 3.0);
            const double h = (*size_)(centroid);
            // The size test looks at the longest edge refinement can split: ring edges (both ends
            // on the O-grid ring) are never split, so one longer than the size asked for near the
            // ring would make its triangle bad for ever and the refinement would not end.
            auto ring = [&](int i, int j) { return fh->vertex(i)->info().ring && fh->vertex(j)->info().ring; };
            double longest = 0.0;
            if (!ring(1, 2)) longest = std::max(longest, a);
            if (!ring(2, 0)) longest = std::max(longest, b);
            if (!ring(0, 1)) longest = std::max(longest, c);
            q = Quality(area * area / (l[2] * l[1]), longest / (h * h));
            const CGAL::Mesh_2::Face_badness badness = operator()(q);
            if (badness == CGAL::Mesh_2::NOT_BAD) return badness;
            // Its refinement point, the circumcentre, beyond a ring edge (inside the O-grid) can
            // be inserted neither there nor by splitting that edge (ring edges stay whole): no
            // refinement can mend this triangle, so it stands (else the refinement never ends).
            const Point cc = CGAL::circumcenter(pa, pb, pc);
            for (int i = 0; i < 3; ++i) {
                const int j = (i + 1) % 3, k = (i + 2) % 3;
                if (!ring(i, j)) continue;
                const Point& u = fh->vertex(i)->point();
                const Point& v = fh->vertex(j)->point();
                if (CGAL::orientation(u, v, cc) != CGAL::orientation(u, v, fh->vertex(k)->point()))
                    return CGAL::Mesh_2::NOT_BAD;
            }
            return badness;
        }

    private:
        const SizeFn* size_;
    };

    Is_bad is_bad_object() const { return Is_bad(this->bound(), size_, this->traits); }

private:
    const SizeFn* size_;
};

// Gabriel conformity of a constrained edge judged from the domain side only. CGAL's own test
// also looks at the vertex opposite the edge in the hole (inside the O-grid ring), which across
// a thin trailing edge lies well inside the edge's diametral circle and would make the mesher
// split ring edges for nothing.
struct DomainSideGabriel : public CGAL::Mesh_2::Is_locally_conforming_Gabriel<CDT> {
    using Base = CGAL::Mesh_2::Is_locally_conforming_Gabriel<CDT>;
    using VH = CDT::Vertex_handle;
    // Ring edges are never refined: they count as conforming whatever lies near them.
    static bool ring(const VH& a, const VH& b) { return a->info().ring && b->info().ring; }

    bool operator()(const CDT& tr, const CDT::Face_handle& fh, const int i) const {
        const VH& va = fh->vertex(tr.cw(i));
        const VH& vb = fh->vertex(tr.ccw(i));
        if (ring(va, vb)) return true;
        const VH& vi = fh->vertex(i);
        const CDT::Face_handle nb = fh->neighbor(i);
        const VH& mvi = tr.tds().mirror_vertex(fh, i);
        const bool here = !fh->is_in_domain() || tr.is_infinite(vi) || Base::operator()(tr, va, vb, vi->point());
        const bool there = !nb->is_in_domain() || tr.is_infinite(mvi) || Base::operator()(tr, va, vb, mvi->point());
        return here && there;
    }
    bool operator()(const CDT& tr, const VH& va, const VH& vb) const {
        CDT::Face_handle fh;
        int i = 0;
        tr.is_edge(va, vb, fh, i);
        return operator()(tr, fh, i);
    }
    bool operator()(const CDT& tr, const CDT::Face_handle& fh, const int i, const Point& p) const {
        if (ring(fh->vertex(tr.cw(i)), fh->vertex(tr.ccw(i)))) return true;
        return Base::operator()(tr, fh, i, p);
    }
    bool operator()(const CDT& tr, const VH& va, const VH& vb, const Point& p) const {
        if (ring(va, vb)) return true;
        return Base::operator()(tr, va, vb, p);
    }
};

// Throws RefinementStuck once the triangulation has grown past `max_vertices`, or after a long
// run of steps that added no point (a point refused for ever), naming a refinement point.
struct Progress {
    std::size_t max_vertices = 0;
    std::size_t last_count = 0, idle = 0;
    void check(const CDT& tr) {
        const std::size_t n = tr.number_of_vertices();
        idle = n == last_count ? idle + 1 : 0;
        last_count = n;
        if (n <= max_vertices && idle <= 100000) return;
        Point last = tr.finite_vertices_begin()->point();
        for (auto v = tr.finite_vertices_begin(); v != tr.finite_vertices_end(); ++v)
            if (v->info().v == 0) last = v->point();
        throw RefinementStuck("the source mesh's refinement does not end (" +
                              std::string(n > max_vertices ? "over " + std::to_string(max_vertices) + " points"
                                                           : "100000 steps without a new point") +
                              ", near (m', theta) = (" + std::to_string(last.x()) + ", " + std::to_string(last.y()) +
                              "))");
    }
};

// CGAL's Delaunay_mesher_2 with the domain-side conformity test; each refine_mesh() call
// re-marks the domain and rescans, so points inserted between calls are taken into account.
class PassageMesher {
public:
    using Edges_level = CGAL::Mesh_2::Refine_edges_with_clusters<CDT, DomainSideGabriel>;
    using Faces_level = CGAL::Mesh_2::Refine_faces<CDT, GradedCriteria, Edges_level>;

    PassageMesher(CDT& tr, const GradedCriteria& criteria)
        : tr_(tr),
          criteria_(criteria),
          clusters_(tr),
          edges_(tr, clusters_, null_level_),
          faces_(tr, criteria_, edges_),
          visitor_(faces_, edges_, null_visitor_) {}

    template <class It>
    void set_seeds(It b, It e, bool mark) {
        seeds_.assign(b, e);
        mark_ = mark;
    }
    // Refines until no triangle is bad, giving up as Progress says.
    void refine_mesh(Progress& progress) {
        CGAL::Delaunay_mesher_2<CDT, GradedCriteria>::mark_facets(tr_, seeds_.begin(), seeds_.end(), mark_);
        clusters_.create_clusters();
        edges_.scan_triangulation();
        faces_.scan_triangulation();
        while (!faces_.is_algorithm_done()) {
            faces_.one_step(visitor_);
            progress.check(tr_);
        }
    }

private:
    CDT& tr_;
    GradedCriteria criteria_;
    CGAL::Null_mesher_level null_level_;
    CGAL::Null_mesh_visitor null_visitor_;
    CGAL::Mesh_2::Clusters<CDT> clusters_;
    Edges_level edges_;
    Faces_level faces_;
    CGAL::Mesh_2::Refine_edges_visitor_from_faces<Faces_level> visitor_;
    std::vector<Point> seeds_;
    bool mark_ = false;
};

}  // namespace

namespace {

// Inserts the domain's outer polygon and hole, each closed by constraints, then its extra
// points. The boundary points are numbered from 1 (0 marks a refinement point).
void insert_domain(CDT& cdt, const PlanarDomain& domain) {
    std::vector<CDT::Vertex_handle> handles;
    int next = 0;
    for (const auto* poly : {&domain.outer, &domain.hole}) {
        const std::size_t first = handles.size();
        for (const Vec2& p : *poly) {
            CDT::Vertex_handle v = cdt.insert(Point(p.x(), p.y()));
            if (v->info().v != 0) throw MeshingError("the source mesh's boundary points are not distinct");
            v->info().v = ++next;  // 1-based while building; 0 marks a refinement point
            v->info().ring = poly == &domain.hole;
            handles.push_back(v);
        }
        for (std::size_t i = first; i < handles.size(); ++i)
            cdt.insert_constraint(handles[i], handles[i + 1 < handles.size() ? i + 1 : first]);
    }
    for (const Vec2& p : domain.extra) cdt.insert(Point(p.x(), p.y()));
}

// The most points a graded mesh of this domain can need: its area filled at the smallest
// size asked anywhere on its boundary, ten times over.
std::size_t most_points(const PlanarDomain& domain, const std::function<double(const Vec2&)>& size) {
    const std::size_t n_input = domain.outer.size() + domain.hole.size();
    double h_min = 1e300;
    for (const auto* poly : {&domain.outer, &domain.hole})
        for (const Vec2& p : *poly) h_min = std::min(h_min, size(p));
    const double area = std::abs(signed_area(domain.outer)) - std::abs(signed_area(domain.hole));
    const double fill = area / (std::sqrt(3.0) / 4.0 * h_min * h_min);
    return static_cast<std::size_t>(std::min(1e9, 10.0 * fill)) + 10 * n_input + 1000;
}

// Which segment a point lies on (by distance; -1 if none): the outer polygon's (numbered from
// 0), and unless \p outer_only the hole's after them.
int segment_of(const PlanarDomain& domain, const Vec2& p, bool outer_only) {
    const std::size_t n_outer = domain.outer.size(), n_input = n_outer + domain.hole.size();
    const std::size_t n = outer_only ? n_outer : n_input;
    int best = -1;
    double best_d = 1e300;
    for (std::size_t i = 0; i < n; ++i) {
        const bool in_outer = i < n_outer;
        const std::vector<Vec2>& poly = in_outer ? domain.outer : domain.hole;
        const std::size_t j = in_outer ? i : i - n_outer;
        const Vec2& a = poly[j];
        const Vec2& b = poly[(j + 1) % poly.size()];
        const double d = point_segment_distance(p, a, b);
        if (d < best_d && d <= 1e-9 * (b - a).norm()) {
            best_d = d;
            best = static_cast<int>(i);
        }
    }
    return best;
}

// Whether \p v is an end of a constrained edge.
bool on_constraint(const CDT& cdt, CDT::Vertex_handle v) {
    bool on = false;
    auto e = cdt.incident_edges(v), done = e;
    if (e != nullptr) do {
            if (cdt.is_constrained(*e)) on = true;
        } while (++e != done);
    return on;
}

// Whether a boundary vertex lies at p to round-off (both sides of a pair may have been split
// by the refinement itself, at positions equal up to the last bits). Boundary points sit on
// the convex hull, where locate() answers with infinite faces: compare with every vertex on
// a constraint instead.
bool has_vertex_near(const CDT& cdt, const Vec2& p, double tol) {
    for (auto e = cdt.constrained_edges_begin(); e != cdt.constrained_edges_end(); ++e)
        for (int side : {CDT::cw(e->second), CDT::ccw(e->second)}) {
            const Point& q = e->first->vertex(side)->point();
            if ((Vec2(q.x(), q.y()) - p).norm() <= tol) return true;
        }
    return false;
}

// Refines until no triangle is bad, giving up as \p progress says.
template <class Mesher>
void refine(Mesher& mesher, CDT& cdt, Progress& progress) {
    if constexpr (std::is_same_v<Mesher, PassageMesher>) {
        mesher.refine_mesh(progress);
    } else {
        mesher.init();
        while (!mesher.is_refinement_done()) {
            mesher.try_one_step_refine_mesh();
            progress.check(cdt);
        }
    }
}

// Points the refinement added on constraints: on a paired outer segment, the image each lacks on
// the partner segment into \p missing (with that segment); false if one lies on the hole.
bool find_missing_images(const CDT& cdt, const PlanarDomain& domain, double tol,
                         std::vector<std::pair<Vec2, int>>& missing) {
    const std::size_t n_outer = domain.outer.size();
    for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) {
        if (v->info().v != 0) continue;
        if (!on_constraint(cdt, v)) continue;
        const Vec2 p(v->point().x(), v->point().y());
        const int seg = segment_of(domain, p, false);
        if (seg < 0 || seg >= static_cast<int>(n_outer)) return false;
        const int partner = domain.partner.empty() ? -1 : domain.partner[static_cast<std::size_t>(seg)];
        if (partner < 0) continue;
        const Vec2 image = p + domain.shift[static_cast<std::size_t>(seg)];
        if (!has_vertex_near(cdt, image, tol)) missing.push_back({image, partner});
    }
    return true;
}

// Insert each image on its constrained edge itself, splitting the constraint, even
// where round-off puts it a hair off the segment.
void insert_images(CDT& cdt, const std::vector<std::pair<Vec2, int>>& missing, double tol) {
    for (const auto& [image, partner] : missing) {
        (void)partner;
        if (has_vertex_near(cdt, image, tol)) continue;
        bool placed = false;
        for (auto e = cdt.finite_edges_begin(); e != cdt.finite_edges_end() && !placed; ++e) {
            if (!cdt.is_constrained(*e)) continue;
            const auto va = e->first->vertex(CDT::cw(e->second));
            const auto vb = e->first->vertex(CDT::ccw(e->second));
            const Vec2 pa(va->point().x(), va->point().y()), pb(vb->point().x(), vb->point().y());
            if (point_segment_distance(image, pa, pb) <= 1e-9 * (pb - pa).norm() &&
                (image - pa).norm() > 1e-9 * (pb - pa).norm() && (image - pb).norm() > 1e-9 * (pb - pa).norm()) {
                // Replace the constraint by two through the image: robust even where
                // round-off puts the image a hair off the segment.
                const CDT::Face_handle f = e->first;
                const int i = e->second;
                cdt.remove_constrained_edge(f, i);
                const CDT::Vertex_handle vp = cdt.insert(Point(image.x(), image.y()));
                cdt.insert_constraint(va, vp);
                cdt.insert_constraint(vp, vb);
                placed = true;
                break;  // the edge iterator is stale now
            }
        }
        if (!placed) throw MeshingError("a periodic node's image has no boundary segment to lie on");
    }
}

// The triangulation's domain as a PlanarMesh: the input points, then the refinement points
// that belong to a triangle of the domain, each with its outer segment (or -1).
PlanarMesh collect(CDT& cdt, const PlanarDomain& domain) {
    PlanarMesh out;
    out.points.reserve(cdt.number_of_vertices());
    for (const Vec2& p : domain.outer) out.points.push_back(p);
    for (const Vec2& p : domain.hole) out.points.push_back(p);
    out.segment.assign(out.points.size(), -1);
    // Points the refinement left outside the domain (in the hole) belong to no triangle.
    std::set<CDT::Vertex_handle> used;
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
        if (f->is_in_domain())
            for (int k = 0; k < 3; ++k) used.insert(f->vertex(k));
    for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) {
        if (v->info().v == 0 && used.count(v)) {
            v->info().v = static_cast<int>(out.points.size()) + 1;
            const Vec2 p(v->point().x(), v->point().y());
            out.points.push_back(p);
            out.segment.push_back(on_constraint(cdt, v) ? segment_of(domain, p, true) : -1);
        }
    }
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
        if (!f->is_in_domain()) continue;
        out.triangles.push_back({f->vertex(0)->info().v - 1, f->vertex(1)->info().v - 1, f->vertex(2)->info().v - 1});
    }
    return out;
}

// The domain triangulated and refined with \p Mesher. With \p split_outer, a refinement point
// on a paired outer segment gets its image on the partner segment and the refinement goes on,
// until none is missing; if one lies on the hole, \p ring_split is set and nothing returned.
template <class Mesher>
PlanarMesh run(const PlanarDomain& domain, const std::function<double(const Vec2&)>& size, double aspect_bound,
               bool split_outer, bool& ring_split) {
    CDT cdt;
    insert_domain(cdt, domain);
    Progress progress;
    progress.max_vertices = most_points(domain, size);
    const GradedCriteria::SizeFn fn = size;
    Mesher mesher(cdt, GradedCriteria(aspect_bound, &fn));
    const std::vector<Point> seeds{Point(domain.hole_seed.x(), domain.hole_seed.y())};
    mesher.set_seeds(seeds.begin(), seeds.end(), false);  // the seed's component is outside
    const double tol = 1e-9 * std::abs(domain.shift.empty() ? 1.0 : domain.shift.front().norm());
    ring_split = false;
    for (int round = 0; round < 50; ++round) {
        refine(mesher, cdt, progress);
        if (!split_outer) break;
        std::vector<std::pair<Vec2, int>> missing;
        if (!find_missing_images(cdt, domain, tol, missing)) {
            ring_split = true;
            return {};
        }
        if (missing.empty()) break;
        insert_images(cdt, missing, tol);
        if (round == 49) throw MeshingError("the periodic boundary refinement did not settle");
    }
    return collect(cdt, domain);
}

}  // namespace

PlanarMesh triangulate(const PlanarDomain& domain, const std::function<double(const Vec2&)>& size,
                       double aspect_bound) {
    bool ring_split = false;
    PlanarMesh m;
    try {
        m = run<PassageMesher>(domain, size, aspect_bound, true, ring_split);
    } catch (const RefinementStuck&) {
        ring_split = true;  // as when the ring would be split: keep every boundary segment whole
    }
    if (!ring_split) return m;
    return run<CGAL::Delaunay_mesher_no_edge_refinement_2<CDT, GradedCriteria>>(domain, size, aspect_bound, false,
                                                                                ring_split);
}

}  // namespace turbo::detail
