#pragma once
/// \file memory.h
/// \brief A hint to the kernel for large arrays: transparent huge pages.

#include <cstddef>

namespace turbo {

/// \brief Asks for transparent huge pages under the whole 2 MB pages within [p, p + bytes) (if
/// there are two or more), so that first writes fault 2 MB at a time where the system's
/// transparent_hugepage setting allows it. A hint only: nothing else changes, and a refusal is
/// ignored.
void advise_huge_pages(const void* p, std::size_t bytes);

}  // namespace turbo
