#include "turbo/atomic_file.h"

#include "turbo/error.h"

#include <unistd.h>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

namespace turbo {

namespace fs = std::filesystem;

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
    const fs::path target(path);
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw IOError(path + ": the folder " + dir.string() + " does not exist");
    if (fs::is_directory(target, ec)) throw IOError(path + ": is a directory");
    // Unique per process and call, beside the target so that the rename stays on one file
    // system.
    static unsigned counter = 0;
    const fs::path tmp = dir / ("." + target.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
                                std::to_string(counter++));
    try {
        {
            std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
            if (!out) throw IOError(path + ": cannot create a file in " + dir.string());
            write(out);
            out.flush();
            if (!out) throw IOError(path + ": write error");
        }
        fs::rename(tmp, target, ec);
        if (ec) throw IOError(path + ": cannot rename the finished file: " + ec.message());
    } catch (...) {
        fs::remove(tmp, ec);
        throw;
    }
}

}  // namespace turbo
