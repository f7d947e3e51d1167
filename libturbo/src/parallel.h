#pragma once
// Internal: running independent jobs (one per layer) on a few threads.

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace turbo::detail {

// Helper threads that stay for many short parallel loops (node insertion's trials: thousands
// of loops of a fraction of a millisecond each, where starting threads per loop would cost more
// than the loop). A helper spins briefly for the next loop, then sleeps.
class Workers {
public:
    explicit Workers(int threads) {
        try {
            for (int t = 1; t < threads; ++t) pool_.emplace_back([this] { serve(); });
        } catch (...) {  // a thread that could not start: stop the others, then fail
            shut_down();
            throw;
        }
    }
    ~Workers() { shut_down(); }
    Workers(const Workers&) = delete;
    Workers& operator=(const Workers&) = delete;

    int threads() const { return static_cast<int>(pool_.size()) + 1; }

    // Runs job(i) for i in [0, n) on every thread, the caller's included; rethrows the first
    // failure (lowest i) once all are done.
    void run(int n, const std::function<void(int)>& job) {
        if (pool_.empty() || n <= 1) {
            for (int i = 0; i < n; ++i) job(i);
            return;
        }
        {
            std::lock_guard<std::mutex> g(lock_);
            job_ = &job;
            n_ = n;
            next_.store(0);
            failed_at_ = n;
            failure_ = nullptr;
            busy_.store(static_cast<int>(pool_.size()));
            ++generation_;
        }
        wake_.notify_all();
        work();
        while (busy_.load() > 0) std::this_thread::yield();
        job_ = nullptr;
        if (failure_) std::rethrow_exception(failure_);
    }

private:
    void shut_down() {
        {
            std::lock_guard<std::mutex> g(lock_);
            stop_ = true;
            ++generation_;
        }
        wake_.notify_all();
        for (auto& t : pool_) t.join();
        pool_.clear();
    }
    void work() {
        for (int i; (i = next_.fetch_add(1)) < n_;) {
            try {
                (*job_)(i);
            } catch (...) {
                std::lock_guard<std::mutex> g(lock_);
                if (i < failed_at_) {
                    failed_at_ = i;
                    failure_ = std::current_exception();
                }
            }
        }
    }
    void serve() {
        unsigned long seen = 0;
        for (;;) {
            // Spin a little for the next loop (they come a fraction of a millisecond apart), then sleep.
            for (int spin = 0; spin < 20000 && generation_.load() == seen; ++spin) std::this_thread::yield();
            {
                std::unique_lock<std::mutex> g(lock_);
                wake_.wait(g, [&] { return generation_.load() != seen; });
                seen = generation_.load();
                if (stop_) return;
            }
            work();
            busy_.fetch_sub(1);
        }
    }

    std::vector<std::thread> pool_;
    std::mutex lock_;
    std::condition_variable wake_;
    std::atomic<unsigned long> generation_{0};
    bool stop_ = false;
    const std::function<void(int)>* job_ = nullptr;
    int n_ = 0;
    std::atomic<int> next_{0}, busy_{0};
    int failed_at_ = 0;
    std::exception_ptr failure_;
};

// A second thread lent to one owner thread for the parts of its loop that split in two. The
// owner calls both(f) for f(0) and f(1): on two threads while a helper is there, else one after
// the other on its own. Each part's arithmetic is the same either way, so the results do not
// depend on whether or when help came. A thread whose own work is done calls help(), which
// serves until the owner calls finish() (and returns at once if the owner has not started or has
// finished; Owner calls start() and finish() around a scope). A part that throws is rethrown by
// both() once both parts have ended (the owner's own first).
class Assist {
public:
    // start() at construction, finish() at destruction (on any exit).
    class Owner {
    public:
        explicit Owner(Assist& a) : a_(a) { a_.start(); }
        ~Owner() { a_.finish(); }
        Owner(const Owner&) = delete;
        Owner& operator=(const Owner&) = delete;

    private:
        Assist& a_;
    };

    void start() {
        std::lock_guard<std::mutex> g(lock_);
        started_ = true;
    }
    void finish() {
        std::lock_guard<std::mutex> g(lock_);
        finished_ = true;
        if (state_.load() == idle) state_.store(stop, std::memory_order_release);
    }
    // True while a helper waits for parts (it stays until finish()).
    bool helped() const { return state_.load(std::memory_order_acquire) == idle; }

    template <class F>
    void both(F&& f) {
        if (!helped()) {
            f(0);
            f(1);
            return;
        }
        call_ = [](void* c) { (*static_cast<std::remove_reference_t<F>*>(c))(1); };
        context_ = static_cast<void*>(&f);
        failure_ = nullptr;
        state_.store(posted, std::memory_order_release);
        std::exception_ptr mine;
        try {
            f(0);
        } catch (...) {
            mine = std::current_exception();
        }
        for (int spin = 0; state_.load(std::memory_order_acquire) != done; ++spin) relax_cpu(spin);
        state_.store(idle, std::memory_order_release);
        if (mine) std::rethrow_exception(mine);
        if (failure_) std::rethrow_exception(failure_);
    }

    void help() {
        {
            std::lock_guard<std::mutex> g(lock_);
            if (!started_ || finished_) return;
            state_.store(idle, std::memory_order_release);
        }
        for (int spin = 0;; ++spin) {
            const int s = state_.load(std::memory_order_acquire);
            if (s == stop) return;
            if (s != posted) {
                relax_cpu(spin);
                continue;
            }
            spin = 0;
            try {
                call_(context_);
            } catch (...) {
                failure_ = std::current_exception();
            }
            state_.store(done, std::memory_order_release);
        }
    }

private:
    // A pause while waiting; after a while, a yield, so a waiter that shares a core with the
    // thread it waits for (more threads than free cores) lets it run.
    static void relax_cpu(int spin) {
        if (spin > 4000) {
            std::this_thread::yield();
            return;
        }
#if defined(__x86_64__) || defined(__i386__)
        __builtin_ia32_pause();
#else
        std::this_thread::yield();
#endif
    }
    enum { absent, idle, posted, done, stop };
    std::mutex lock_;
    bool started_ = false, finished_ = false;
    std::atomic<int> state_{absent};
    void (*call_)(void*) = nullptr;
    void* context_ = nullptr;
    std::exception_ptr failure_;
};

// Runs job(k) for k in [0, n) on `threads` workers (one loop: the helpers end with it);
// rethrows the first failure (lowest k).
template <class Job>
void parallel_for(int n, int threads, const Job& job) {
    threads = std::max(1, std::min(threads, n));
    if (threads == 1) {
        for (int k = 0; k < n; ++k) job(k);
        return;
    }
    Workers(threads).run(n, job);
}

}  // namespace turbo::detail
