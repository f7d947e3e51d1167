// A program outside the project that links the installed libturbo. It meshes a blade through
// the public pipeline exactly as `turbo mesh BLADE -o OUT.om` does and writes the stack (the
// test compares the bytes), runs the stages one by one on the cascade preset (source, mapping
// with layer advancing, extrusion, certificate), and links the TetGen baseline (turbo::tet) to
// mesh that passage's boundary surface.
//
// usage: consumer BLADE OUT.om
#include <turbo/advance.h>
#include <turbo/blade_io.h>
#include <turbo/blade_surface.h>
#include <turbo/boundary_surface.h>
#include <turbo/error.h>
#include <turbo/extrude.h>
#include <turbo/pipeline.h>
#include <turbo/preset.h>
#include <turbo/section_metrics.h>
#include <turbo/source.h>
#include <turbo/stack_io.h>
#include <turbo/tet.h>
#include <turbo/version.h>
#include <turbo/volume_io.h>
#include <turbo/volume_mesh.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

namespace {

// The whole method at turbo mesh's defaults, written as turbo mesh writes a stack.
bool mesh_as_the_driver(const char* blade, const char* out) {
    turbo::MeshOptions options;
    options.threads = 2;
    options.volume = false;
    const turbo::MeshResult r = turbo::mesh_blade(turbo::read_blade(blade), options);
    std::ofstream f(out, std::ios::binary);
    turbo::write_stack(f, r.stack);
    std::cout << blade << ": " << r.report.stages.size() << " stages, min tau " << r.report.min_tau << "\n";
    return static_cast<bool>(f) && r.report.inverted == 0;
}

// The stages one by one, and the TetGen baseline.
bool stages_one_by_one() {
    const turbo::BladeSurface rotor(turbo::generate_blade(turbo::preset("rotor88")));
    const double twist =
        turbo::measure_section(rotor.section(0.0)).stagger - turbo::measure_section(rotor.section(1.0)).stagger;
    turbo::SourceOptions o;
    o.layers = 11;
    turbo::LayerStack stack =
        turbo::build_source(turbo::BladeSurface(turbo::generate_blade(turbo::preset("cascade"))), o);
    turbo::advance_layers(stack);
    const turbo::VolumeMesh mesh = turbo::extrude(stack);
    const turbo::VolumeCheck check = turbo::certify_volume(mesh);
    const turbo::VolumeMesh tets = turbo::tetrahedralize(turbo::boundary_surface(mesh), {});
    const bool tets_valid = turbo::check_volume(tets).valid() && tets.nodes.size() > mesh.nodes.size() / 10;
    std::ostringstream msh;
    turbo::write_msh(msh, mesh);
    std::cout << "libturbo " << TURBO_VERSION << ": rotor88 twist " << twist << " deg; cascade: " << mesh.nodes.size()
              << " nodes, " << mesh.cell_count() << " cells, valid: " << check.valid() << ", " << msh.str().size()
              << " bytes of .msh; TetGen: " << tets.nodes.size() << " nodes, " << tets.cell_count()
              << " tetrahedra, valid: " << tets_valid << "\n";
    const std::size_t cells = 10 * (stack.mesh().n_faces() + static_cast<std::size_t>(stack.ni() * (stack.nj() - 1)));
    return std::abs(twist - 88.0) < 1.0 && check.valid() && tets_valid && mesh.cell_count() == cells;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 3) {
        std::cerr << "usage: consumer BLADE OUT.om\n";
        return 1;
    }
    try {
        return mesh_as_the_driver(argv[1], argv[2]) && stages_one_by_one() ? 0 : 1;
    } catch (const turbo::Error& e) {
        std::cerr << "consumer: " << e.what() << "\n";
        return 1;
    }
}
