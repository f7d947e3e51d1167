#pragma once
// Internal: asking the kernel for transparent huge pages under the large arrays of a big mesh
// (the volume mesh, the writers' buffers, a stack file's bytes). Each 4 KB page of fresh memory
// costs a page fault when first written; at 10 million nodes these arrays are gigabytes, and on
// a virtual machine a fault is dear. madvise(MADV_HUGEPAGE) on the array's
// whole 2 MB pages before they are first written lets each fault map 2 MB (where the system's
// transparent_hugepage setting is "madvise" or "always"). A hint only: where it is refused or
// unknown nothing changes, and the arrays' contents never depend on it.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace turbo::detail {

// Asks for huge pages under the whole 2 MB pages within [p, p + bytes), if there are two or more.
inline void advise_huge_pages(const void* p, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr std::uintptr_t huge = std::uintptr_t{2} << 20;
    const auto begin = reinterpret_cast<std::uintptr_t>(p);
    const std::uintptr_t first = (begin + huge - 1) & ~(huge - 1), last = (begin + bytes) & ~(huge - 1);
    if (last >= first + 2 * huge) (void)::madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#else
    (void)p;
    (void)bytes;
#endif
}

// v.reserve(n), the new storage advised before anything is written to it.
template <class T>
void reserve_huge(std::vector<T>& v, std::size_t n) {
    if (n <= v.capacity()) return;
    v.reserve(n);
    advise_huge_pages(v.data(), v.capacity() * sizeof(T));
}

// A vector of n value-initialised elements on advised storage.
template <class T>
std::vector<T> huge_vector(std::size_t n) {
    std::vector<T> v;
    reserve_huge(v, n);
    v.resize(n);
    return v;
}

inline void reserve_huge(std::string& s, std::size_t n) {
    if (n <= s.capacity()) return;
    s.reserve(n);
    advise_huge_pages(s.data(), s.capacity());
}

}  // namespace turbo::detail
