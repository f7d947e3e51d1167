#pragma once
// Internal: running independent jobs (one per layer) on a few threads.

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace turbo::detail {

// Runs job(k) for k in [0, n) on `threads` workers; rethrows the first failure (lowest k).
template <class Job>
void parallel_for(int n, int threads, const Job& job) {
    threads = std::max(1, std::min(threads, n));
    if (threads == 1) {
        for (int k = 0; k < n; ++k) job(k);
        return;
    }
    std::atomic<int> next{0};
    std::mutex lock;
    int failed_at = n;
    std::exception_ptr failure;
    auto work = [&] {
        for (int k; (k = next.fetch_add(1)) < n;) {
            try {
                job(k);
            } catch (...) {
                std::lock_guard<std::mutex> g(lock);
                if (k < failed_at) {
                    failed_at = k;
                    failure = std::current_exception();
                }
            }
        }
    };
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(work);
    for (auto& t : pool) t.join();
    if (failure) std::rethrow_exception(failure);
}

}  // namespace turbo::detail
