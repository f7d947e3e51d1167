// The CGNS/HDF5 writer (the only file that includes the CGNS library).

#include "turbo/error.h"
#include "turbo/volume_io.h"

#include "huge_pages.h"

#include <cgnslib.h>

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

namespace turbo {

namespace {

// Closes the file on every path out; turns CGNS failures into IOError with its message.
class CgnsFile {
public:
    explicit CgnsFile(const std::string& path) {
        if (cg_open(path.c_str(), CG_MODE_WRITE, &fn_) != CG_OK) fail("cannot create the file");
    }
    ~CgnsFile() {
        if (fn_ >= 0) cg_close(fn_);
    }
    CgnsFile(const CgnsFile&) = delete;
    CgnsFile& operator=(const CgnsFile&) = delete;
    int fn() const { return fn_; }
    void close() {
        const int fn = fn_;
        fn_ = -1;
        if (cg_close(fn) != CG_OK) fail("cannot close the file");
    }
    static void check(int status, const char* what) {
        if (status != CG_OK) fail(what);
    }
    [[noreturn]] static void fail(const char* what) {
        throw IOError(std::string("CGNS: ") + what + ": " + cg_get_error());
    }

private:
    int fn_ = -1;
};

}  // namespace

void write_cgns(const std::string& path, const VolumeMesh& m) {
    // Debian's libcgns is built with 32-bit cgsize_t: node and element numbers must fit.
    std::size_t longest = 0;  // the longest connectivity array: its length is a cgsize_t too
    for (const CellBlock& b : m.cells) longest = std::max(longest, b.nodes.size());
    const auto cap = static_cast<std::size_t>(std::numeric_limits<cgsize_t>::max());
    if (m.nodes.size() + 1 > cap || m.cell_count() + m.face_count() + 1 > cap || longest > cap)
        throw IOError("CGNS: " + std::to_string(m.nodes.size()) + " nodes and " +
                      std::to_string(m.cell_count() + m.face_count()) + " elements (" + std::to_string(longest) +
                      " connectivity entries) do not fit this CGNS library's " + std::to_string(8 * sizeof(cgsize_t)) +
                      "-bit indices");
    CgnsFile file(path);
    const int fn = file.fn();
    int B = 0, Z = 0, C = 0, S = 0, BC = 0, I = 0;
    // Dimensional exponents (mass, length, time, temperature, angle) of lengths and angles.
    const float length[5] = {0.0f, 1.0f, 0.0f, 0.0f, 0.0f}, radians[5] = {0.0f, 0.0f, 0.0f, 0.0f, 1.0f};
    CgnsFile::check(cg_base_write(fn, "Base", 3, 3, &B), "base");
    CgnsFile::check(cg_goto(fn, B, "end"), "base");
    CgnsFile::check(cg_units_write(CGNS_ENUMV(Kilogram), CGNS_ENUMV(Meter), CGNS_ENUMV(Second), CGNS_ENUMV(Kelvin),
                                   CGNS_ENUMV(Radian)),
                    "units");
    CgnsFile::check(cg_dataclass_write(CGNS_ENUMV(Dimensional)), "data class");
    const cgsize_t size[3] = {static_cast<cgsize_t>(m.nodes.size()), static_cast<cgsize_t>(m.cell_count()), 0};
    CgnsFile::check(cg_zone_write(fn, B, volume_name(), size, CGNS_ENUMV(Unstructured), &Z), "zone");
    {
        std::vector<double> c = detail::huge_vector<double>(m.nodes.size());
        const char* names[3] = {"CoordinateX", "CoordinateY", "CoordinateZ"};
        for (int d = 0; d < 3; ++d) {
            for (std::size_t i = 0; i < c.size(); ++i) c[i] = m.nodes[i][d];
            CgnsFile::check(cg_coord_write(fn, B, Z, CGNS_ENUMV(RealDouble), names[d], c.data(), &C), "coordinates");
            CgnsFile::check(cg_goto(fn, B, "Zone_t", Z, "GridCoordinates_t", 1, "DataArray_t", C, "end"),
                            "coordinates");
            CgnsFile::check(cg_exponents_write(CGNS_ENUMV(RealSingle), length), "coordinate units");
        }
    }
    cgsize_t next = 1;  // element numbers run on across sections
    auto section = [&](const std::string& name, CGNS_ENUMT(ElementType_t) type, const std::vector<NodeId>& ids,
                       int nv) {
        if (ids.empty()) return;
        std::vector<cgsize_t> conn = detail::huge_vector<cgsize_t>(ids.size());
        for (std::size_t i = 0; i < ids.size(); ++i) conn[i] = static_cast<cgsize_t>(ids[i] + 1);
        const cgsize_t count = static_cast<cgsize_t>(ids.size() / static_cast<std::size_t>(nv));
        CgnsFile::check(cg_section_write(fn, B, Z, name.c_str(), type, next, next + count - 1, 0, conn.data(), &S),
                        "element section");
        next += count;
    };
    for (const CellBlock& b : m.cells) {
        if (b.type == CellType::hex) section("Hexahedra", CGNS_ENUMV(HEXA_8), b.nodes, 8);
        if (b.type == CellType::prism) section("Prisms", CGNS_ENUMV(PENTA_6), b.nodes, 6);
        if (b.type == CellType::tet) section("Tetrahedra", CGNS_ENUMV(TETRA_4), b.nodes, 4);
    }
    for (int p = 0; p < patch_count; ++p) {
        const PatchFaces& f = m.patches[static_cast<std::size_t>(p)];
        const std::string name = patch_name(static_cast<Patch>(p));
        const bool both = !f.triangles.empty() && !f.quads.empty();
        const cgsize_t first = next;
        section(both ? name + "_triangles" : name, CGNS_ENUMV(TRI_3), f.triangles, 3);
        section(both ? name + "_quads" : name, CGNS_ENUMV(QUAD_4), f.quads, 4);
        if (next == first) continue;
        const Patch patch = static_cast<Patch>(p);
        const CGNS_ENUMT(BCType_t) type = patch == Patch::inlet    ? CGNS_ENUMV(BCInflow)
                                          : patch == Patch::outlet ? CGNS_ENUMV(BCOutflow)
                                          : (patch == Patch::periodic_lower || patch == Patch::periodic_upper)
                                              ? CGNS_ENUMV(BCTypeUserDefined)
                                              : CGNS_ENUMV(BCWall);
        const cgsize_t range[2] = {first, next - 1};
        CgnsFile::check(cg_boco_write(fn, B, Z, name.c_str(), type, CGNS_ENUMV(PointRange), 2, range, &BC),
                        "boundary condition");
        CgnsFile::check(cg_boco_gridlocation_write(fn, B, Z, BC, CGNS_ENUMV(FaceCenter)),
                        "boundary condition location");
    }
    // The periodic pair, both ways: each node of one side with its twin on the other, and the
    // transform from this side to the donor side.
    if (!m.periodic.empty()) {
        std::vector<cgsize_t> lower, upper;
        for (const auto& [a, b] : m.periodic) {
            lower.push_back(static_cast<cgsize_t>(a + 1));
            upper.push_back(static_cast<cgsize_t>(b + 1));
        }
        const bool annular = m.kind == MachineKind::annular;
        for (int dir : {+1, -1}) {
            const auto& here = dir > 0 ? lower : upper;
            const auto& there = dir > 0 ? upper : lower;
            const char* name = dir > 0 ? "periodic_lower_to_upper" : "periodic_upper_to_lower";
            CgnsFile::check(cg_conn_write(fn, B, Z, name, CGNS_ENUMV(Vertex), CGNS_ENUMV(Abutting1to1),
                                          CGNS_ENUMV(PointList), static_cast<cgsize_t>(here.size()), here.data(),
                                          volume_name(), CGNS_ENUMV(Unstructured), CGNS_ENUMV(PointListDonor),
                                          CGNS_ENUMV(Integer), static_cast<cgsize_t>(there.size()), there.data(), &I),
                            "periodic connectivity");
            const float centre[3] = {0.0f, 0.0f, 0.0f};
            const float angle[3] = {0.0f, 0.0f, annular ? static_cast<float>(dir * m.period) : 0.0f};
            const float shift[3] = {0.0f, annular ? 0.0f : static_cast<float>(dir * m.period), 0.0f};
            CgnsFile::check(cg_conn_periodic_write(fn, B, Z, I, centre, angle, shift), "periodic transform");
            for (int a = 1; a <= 3; ++a) {  // RotationCenter, RotationAngle, Translation
                CgnsFile::check(cg_goto(fn, B, "Zone_t", Z, "ZoneGridConnectivity_t", 1, "GridConnectivity_t", I,
                                        "GridConnectivityProperty_t", 1, "Periodic_t", 1, "DataArray_t", a, "end"),
                                "periodic transform");
                CgnsFile::check(cg_exponents_write(CGNS_ENUMV(RealSingle), a == 2 ? radians : length),
                                "periodic transform units");
            }
        }
    }
    file.close();
}

}  // namespace turbo
