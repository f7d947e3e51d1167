#include "system.h"

#include "turbo/memory.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>

#ifdef __linux__
#include <sched.h>
#endif
#ifdef __GLIBC__
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace turbo::cli {

int cgroup_cpus() {
    double limit = 0.0;
    try {
        auto consider = [&](double quota, double period) {
            if (quota > 0.0 && period > 0.0 && (limit == 0.0 || quota / period < limit)) limit = quota / period;
        };
        std::ifstream groups("/proc/self/cgroup");
        std::string line;
        while (std::getline(groups, line)) {  // id:controllers:path
            const auto a = line.find(':'), b = a == std::string::npos ? a : line.find(':', a + 1);
            if (b == std::string::npos) continue;
            const std::string controllers = line.substr(a + 1, b - a - 1);
            const bool v2 = line.compare(0, a, "0") == 0 && controllers.empty();
            const bool v1 = ("," + controllers + ",").find(",cpu,") != std::string::npos;
            if (!v2 && !v1) continue;
            for (std::string path = line.substr(b + 1);;) {
                if (v2) {
                    std::ifstream f("/sys/fs/cgroup" + path + "/cpu.max");
                    std::string quota;
                    double period = 0.0;
                    if (f >> quota >> period && quota != "max") consider(std::stod(quota), period);
                } else {
                    std::ifstream q("/sys/fs/cgroup/cpu" + path + "/cpu.cfs_quota_us"),
                        p("/sys/fs/cgroup/cpu" + path + "/cpu.cfs_period_us");
                    double quota = 0.0, period = 0.0;
                    if (q >> quota && p >> period) consider(quota, period);  // quota -1: none
                }
                if (path.empty() || path == "/") break;
                path.erase(path.find_last_of('/'));
            }
        }
    } catch (...) {  // unreadable or malformed: no limit known
        return 0;
    }
    return limit > 0.0 ? std::max(1, static_cast<int>(std::ceil(limit - 1e-9))) : 0;
}

int default_threads() {
    int n = 0;
#ifdef __linux__
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) == 0) n = CPU_COUNT(&set);
#endif
    if (n <= 0) n = static_cast<int>(std::thread::hardware_concurrency());
    if (const int quota = cgroup_cpus(); quota > 0) n = std::min(n, quota);
    return std::clamp(n, 1, 8);
}

void tune_allocator() {
#ifdef __GLIBC__
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
#ifdef MADV_HUGEPAGE
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    if (tunables && std::strstr(tunables, "malloc.top_pad")) return;
    constexpr std::uintptr_t pad = 64u << 20;
    mallopt(M_TOP_PAD, static_cast<int>(pad));
    const auto top0 = reinterpret_cast<std::uintptr_t>(sbrk(0));
    void* grow = std::malloc(1 << 20);  // the heap grows by it and the pad
    const auto top1 = reinterpret_cast<std::uintptr_t>(sbrk(0));
    const auto at = reinterpret_cast<std::uintptr_t>(grow);
    // Only if the heap grew and the block lies at its top (else glibc mapped it elsewhere):
    // from the block to the break is heap.
    if (grow && top1 >= top0 + pad && at < top1 && at + pad / 2 >= top0) turbo::advise_huge_pages(grow, top1 - at);
    std::free(grow);                // back to the heap's top, which stays (the trim threshold)
    mallopt(M_TOP_PAD, 128 << 10);  // glibc's default again
#endif
#endif
}

}  // namespace turbo::cli
