// OFF reader (turbo-smooth, turbo-quality): an accepted mesh writes and reads back to the same
// bytes and the same mesh.
#include "fuzz.h"

#include "turbo/off_io.h"

#include <cstdint>
#include <sstream>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string bytes(reinterpret_cast<const char*>(data), size);
    fuzz::guarded([&] {
        std::istringstream in(bytes);
        const turbo::PolyMesh mesh = turbo::read_off(in, "fuzz.off");
        for (const auto& f : mesh.faces) {
            fuzz::require(f.size() >= 3, "an accepted face has fewer than 3 vertices");
            for (int v : f)
                fuzz::require(v >= 0 && static_cast<std::size_t>(v) < mesh.points.size(),
                              "an accepted face names no vertex");
        }
        std::ostringstream once;
        turbo::write_off(once, mesh);
        std::istringstream again(once.str());
        const turbo::PolyMesh back = turbo::read_off(again, "fuzz.off");
        fuzz::require(back.points == mesh.points && back.faces == mesh.faces,
                      "write -> read of an accepted OFF changed the mesh");
        std::ostringstream twice;
        turbo::write_off(twice, back);
        fuzz::require(once.str() == twice.str(), "write -> read -> write of an accepted OFF changed its bytes");
    });
    return 0;
}
