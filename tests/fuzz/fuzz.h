#pragma once
// Shared by the libFuzzer targets. Each target feeds the bytes to one reader as a
// user's file would reach it. A reader may refuse the input with a turbo::Error (the tools
// turn it into exit 1 or 2 and one line); anything else is a finding: a crash, a hang, a leak,
// a sanitizer report, another exception type (std::terminate), or a broken property, which
// aborts through require().

#include "turbo/error.h"

#include <cstdio>
#include <cstdlib>
#include <string>

namespace fuzz {

inline void require(bool ok, const char* what) {
    if (!ok) {
        std::fprintf(stderr, "fuzz: property broken: %s\n", what);
        std::abort();
    }
}

// Runs body; a turbo::Error is the reader saying no and ends this input quietly.
template <class F>
void guarded(F&& body) {
    try {
        body();
    } catch (const turbo::Error&) {}
}

}  // namespace fuzz
