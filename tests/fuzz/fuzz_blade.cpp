// Native .blade reader: read_native_blade, then the validation every tool applies
// (BladeSurface). An accepted blade must write and read back to the same bytes.
#include "fuzz.h"

#include "turbo/blade_io.h"
#include "turbo/blade_surface.h"

#include <cstdint>
#include <sstream>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string bytes(reinterpret_cast<const char*>(data), size);
    fuzz::guarded([&] {
        std::istringstream in(bytes);
        const turbo::Blade blade = turbo::read_native_blade(in, "fuzz.blade");
        std::ostringstream once;
        turbo::write_native_blade(once, blade);
        std::istringstream again(once.str());
        std::ostringstream twice;
        turbo::write_native_blade(twice, turbo::read_native_blade(again, "fuzz.blade"));
        fuzz::require(once.str() == twice.str(), "write -> read -> write of an accepted .blade changed its bytes");
        (void)turbo::BladeSurface(blade);
    });
    return 0;
}
