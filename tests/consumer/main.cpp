// A program outside the project that links the installed libturbo: it meshes the cascade
// preset through the public API (source mesh, mapping with layer advancing, smoothing and
// swapping), extrudes it and certifies the volume mesh; and links the TetGen baseline
// (turbo::tet) to mesh the same passage's boundary surface with TetGen.
#include <turbo/advance.h>
#include <turbo/blade_surface.h>
#include <turbo/extrude.h>
#include <turbo/preset.h>
#include <turbo/section_metrics.h>
#include <turbo/source.h>
#include <turbo/tet.h>
#include <turbo/version.h>
#include <turbo/volume_io.h>
#include <turbo/volume_mesh.h>

#include <cmath>
#include <iostream>
#include <sstream>

int main() {
    const turbo::BladeSurface rotor(turbo::generate_blade(turbo::preset("rotor88")));
    const double twist = turbo::measure_section(rotor.section(0.0)).stagger -
                         turbo::measure_section(rotor.section(1.0)).stagger;
    turbo::SourceOptions o;
    o.layers = 11;
    turbo::LayerStack stack = turbo::build_source(turbo::BladeSurface(turbo::generate_blade(turbo::preset("cascade"))), o);
    turbo::advance_layers(stack);
    const turbo::VolumeMesh mesh = turbo::extrude(stack);
    const turbo::VolumeCheck check = turbo::certify_volume(mesh);
    const turbo::VolumeMesh tets = turbo::tetrahedralize(turbo::boundary_surface(mesh), {});
    const bool tets_valid = turbo::check_volume(tets).valid() && tets.nodes.size() > mesh.nodes.size() / 10;
    std::ostringstream msh;
    turbo::write_msh(msh, mesh);
    std::cout << "libturbo " << TURBO_VERSION << ": rotor88 twist " << twist << " deg; cascade: " << mesh.nodes.size()
              << " nodes, " << mesh.cell_count() << " cells, valid: " << check.valid() << ", " << msh.str().size()
              << " bytes of .msh; TetGen: " << tets.nodes.size() << " nodes, " << tets.cell_count() << " tetrahedra, valid: " << tets_valid << "\n";
    return std::abs(twist - 88.0) < 1.0 && check.valid() && tets_valid && mesh.cell_count() == 10 * (stack.mesh().n_faces() + stack.ni() * (stack.nj() - 1)) ? 0 : 1;
}
