// The library's internal thread helpers (libturbo/src/parallel.h): detail::Assist, the second
// thread one owner borrows for the parts of its loop that split in two; and the huge-page hint
// for large arrays (libturbo/src/huge_pages.h).
#include "../libturbo/src/huge_pages.h"
#include "../libturbo/src/parallel.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace turbo::detail {
namespace {

// A helper that has joined runs part 1 of every both() on its own thread, part 0 on the owner's;
// finish() sends it away, and later both() calls run both parts on the owner.
TEST(Assist, AHelperRunsTheSecondPartsUntilTheOwnerFinishes) {
    Assist a;
    a.start();
    EXPECT_FALSE(a.helped());
    std::thread helper([&] { a.help(); });
    while (!a.helped()) std::this_thread::yield();
    const auto owner_id = std::this_thread::get_id();
    std::vector<std::thread::id> ran(2);
    std::vector<long> sum(2, 0);
    for (int round = 0; round < 1000; ++round)
        a.both([&](int part) {
            ran[static_cast<std::size_t>(part)] = std::this_thread::get_id();
            for (int i = 0; i < 100; ++i) sum[static_cast<std::size_t>(part)] += part == 0 ? i : 2 * i;
        });
    EXPECT_EQ(ran[0], owner_id);
    EXPECT_EQ(ran[1], helper.get_id());
    EXPECT_EQ(sum[0], 1000L * 4950);
    EXPECT_EQ(sum[1], 1000L * 9900);
    a.finish();
    helper.join();  // it left
    EXPECT_FALSE(a.helped());
    a.both([&](int part) { ran[static_cast<std::size_t>(part)] = std::this_thread::get_id(); });
    EXPECT_EQ(ran[0], owner_id);
    EXPECT_EQ(ran[1], owner_id);
}

// help() returns at once when the owner has not started (one thread running both chains one
// after the other must not wait for itself) or has finished.
TEST(Assist, HelpReturnsAtOnceWithoutARunningOwner) {
    Assist not_started;
    not_started.help();
    EXPECT_FALSE(not_started.helped());
    Assist finished;
    { const Assist::Owner owner(finished); }
    finished.help();
    EXPECT_FALSE(finished.helped());
}

// A part that throws on the helper is rethrown by both() on the owner, after both parts ended;
// the helper stays for the next call. The Owner guard finishes on the way out of an exception,
// so the helper is not left waiting.
TEST(Assist, AFailingPartIsRethrownAndTheHelperLeavesOnAnException) {
    Assist a;
    std::thread helper;
    std::atomic<int> parts{0};
    try {
        const Assist::Owner owner(a);
        helper = std::thread([&] { a.help(); });
        while (!a.helped()) std::this_thread::yield();
        EXPECT_THROW(a.both([&](int part) {
            ++parts;
            if (part == 1) throw std::runtime_error("part 1");
        }),
                     std::runtime_error);
        EXPECT_EQ(parts.load(), 2);
        EXPECT_TRUE(a.helped());  // still there
        a.both([&](int) { ++parts; });
        EXPECT_EQ(parts.load(), 4);
        throw std::logic_error("the owner's own failure");
    } catch (const std::logic_error&) {}
    helper.join();  // finished by the guard: the helper left
    EXPECT_FALSE(a.helped());
}

// reserve_huge is a reserve (the contents kept, a smaller request ignored) with a hint that
// changes no value; the hint takes any range, mapped or not, without failing.
TEST(HugePages, ReserveKeepsTheContentsAndTheHintChangesNothing) {
    std::vector<double> v{1.0, 2.0, 3.0};
    reserve_huge(v, std::size_t{1} << 20);  // 8 MB: four whole 2 MB pages at least
    EXPECT_GE(v.capacity(), std::size_t{1} << 20);
    EXPECT_EQ(v, (std::vector<double>{1.0, 2.0, 3.0}));
    const double* at = v.data();
    reserve_huge(v, 10);
    EXPECT_EQ(v.data(), at);
    v.resize(std::size_t{1} << 20, 4.0);
    EXPECT_EQ(v[2], 3.0);
    EXPECT_EQ(v.back(), 4.0);
    std::string s = "abc";
    reserve_huge(s, std::size_t{5} << 20);
    EXPECT_GE(s.capacity(), std::size_t{5} << 20);
    EXPECT_EQ(s, "abc");
    const std::vector<int> w = huge_vector<int>(std::size_t{3} << 20);
    EXPECT_EQ(w.size(), std::size_t{3} << 20);
    EXPECT_TRUE(std::all_of(w.begin(), w.end(), [](int x) { return x == 0; }));
    advise_huge_pages(nullptr, 0);
    advise_huge_pages(v.data(), 1);
    advise_huge_pages(reinterpret_cast<const void*>(std::uintptr_t{1} << 40),
                      std::size_t{64} << 20);  // nothing mapped there
    EXPECT_EQ(v[0], 1.0);
}

}  // namespace
}  // namespace turbo::detail
