// make_bad_stacks DIR: writes well-formed stack files that mapping must refuse:
// DIR/no_faces.om (no source triangulation) and DIR/bad_ribs.om (a periodic pair that is not
// one pitch apart on layer 2); and one that extrusion must refuse: DIR/folded.om (a mapped and
// smoothed cascade stack with an interior vertex of layer 2 thrown across a neighbour).

#include "turbo/advance.h"
#include "turbo/preset.h"
#include "turbo/source.h"
#include "turbo/stack_io.h"

#include <fstream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
    if (argc != 2) return 2;
    const std::string dir = argv[1];
    turbo::SourceOptions o;
    o.layers = 5;
    turbo::LayerStack st = turbo::build_source(turbo::BladeSurface(turbo::generate_blade(turbo::preset("rotor88"))), o);
    {
        // Endwalls, layers and O-grids, but no triangulation (as if turbo-source had stopped
        // before meshing).
        std::vector<double> spans;
        for (int k = 0; k < st.layer_count(); ++k) spans.push_back(st.layer(k).span);
        turbo::LayerStack empty(st.endwalls(), spans, st.ni(), st.nj());
        for (int k = 0; k < st.layer_count(); ++k) empty.layer(k).ogrid = st.layer(k).ogrid;
        for (int i = 0; i < st.ni(); ++i) {
            std::vector<turbo::Vec2> per;
            for (int k = 0; k < st.layer_count(); ++k) per.push_back(st.point(k, OpenMesh::VertexHandle(i)));
            empty.add_vertex(turbo::VertexRole::interface, per);
        }
        std::ofstream out(dir + "/no_faces.om", std::ios::binary);
        turbo::write_stack(out, empty);
    }
    for (const auto v : st.mesh().vertices())
        if (st.role(v) == turbo::VertexRole::periodic_upper) {
            st.set_point(2, v, st.point(2, v) + turbo::Vec2(1e-3, 0.0));
            break;
        }
    std::ofstream out(dir + "/bad_ribs.om", std::ios::binary);
    turbo::write_stack(out, st);
    {
        turbo::LayerStack c =
            turbo::build_source(turbo::BladeSurface(turbo::generate_blade(turbo::preset("cascade"))), o);
        turbo::advance_layers(c);
        for (const auto v : c.mesh().vertices())
            if (c.role(v) == turbo::VertexRole::interior) {
                // Three times as far as to a neighbour, beyond it (a push by the sum over the
                // neighbours is nothing where the vertex sits at their centroid).
                const turbo::Vec2 p = c.point(2, v), q = c.point(2, *c.mesh().vv_range(v).begin());
                c.set_point(2, v, p + 3.0 * (q - p));
                break;
            }
        std::ofstream f(dir + "/folded.om", std::ios::binary);
        turbo::write_stack(f, c);
        if (!f) return 1;
    }
    return out ? 0 : 1;
}
