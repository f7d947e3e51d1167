// BladeGen .inf reader with its three curve files. The input is the four files in one, split at
// lines "====": the .inf, hub.curve, shroud.curve, profile.curve (a part left out is a file
// missing). They are written to a private folder and read as turbo-blade --info reads them:
// read_blade on the .inf, then BladeSurface.
#include "fuzz.h"

#include "turbo/blade_io.h"
#include "turbo/blade_surface.h"

#include <unistd.h>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const fs::path& folder() {
    static const fs::path dir = [] {
        std::string t = (fs::temp_directory_path() / "fuzz_inf.XXXXXX").string();
        if (::mkdtemp(t.data()) == nullptr) std::abort();
        return fs::path(t);
    }();
    return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string bytes(reinterpret_cast<const char*>(data), size);
    std::vector<std::string> parts;
    const std::string cut = "\n====\n";
    std::size_t at = 0;
    while (parts.size() < 3) {
        const std::size_t next = bytes.find(cut, at);
        if (next == std::string::npos) break;
        parts.push_back(bytes.substr(at, next - at));
        at = next + cut.size();
    }
    parts.push_back(bytes.substr(at));
    const char* names[] = {"f.inf", "hub.curve", "shroud.curve", "profile.curve"};
    for (std::size_t i = 0; i < 4; ++i) {
        const fs::path p = folder() / names[i];
        std::error_code ec;
        fs::remove(p, ec);
        if (i < parts.size()) std::ofstream(p, std::ios::binary) << parts[i];
    }
    fuzz::guarded([&] { (void)turbo::BladeSurface(turbo::read_blade((folder() / "f.inf").string())); });
    return 0;
}
