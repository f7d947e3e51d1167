// .om stack reader, as every stack tool reads: read_stack. With FUZZ_OM_REPAIR the target first
// repairs the header's byte count and checksum over the mutated bytes, so the input reaches
// OpenMesh's reader and libturbo's checks of the stack behind the checksum (the raw target
// mostly meets the checksum, as a corrupt file on disk does). An accepted stack must write the
// same bytes twice over (write -> read -> write).
#include "fuzz.h"

#include "turbo/stack_io.h"

#include <cstdint>
#include <sstream>

#ifdef FUZZ_OM_REPAIR
#include "turbo/stack_io.h"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::string bytes(reinterpret_cast<const char*>(data), size);
#ifdef FUZZ_OM_REPAIR
    turbo::detail::repair_stack_header(bytes);
#endif
    fuzz::guarded([&] {
        std::istringstream in(bytes, std::ios::binary);
        const turbo::LayerStack stack = turbo::read_stack(in, "fuzz.om");
        std::ostringstream once(std::ios::binary);
        turbo::write_stack(once, stack);
        std::istringstream again(once.str(), std::ios::binary);
        std::ostringstream twice(std::ios::binary);
        turbo::write_stack(twice, turbo::read_stack(again, "fuzz.om"));
        fuzz::require(once.str() == twice.str(), "write -> read -> write of an accepted stack changed its bytes");
    });
    return 0;
}
