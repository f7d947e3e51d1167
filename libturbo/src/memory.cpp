#include "turbo/memory.h"

#include "huge_pages.h"

namespace turbo {

void advise_huge_pages(const void* p, std::size_t bytes) { detail::advise_huge_pages(p, bytes); }

}  // namespace turbo
