cmake_minimum_required(VERSION 3.20)
project(libturbo VERSION 0.1.0 DESCRIPTION "Hybrid meshes of turbomachinery blade passages"
        LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TURBO_BUILD_TOOLS "Build the turbo-* command-line tools" ON)
option(TURBO_BUILD_TESTS "Build the test suite" ON)
option(TURBO_WERROR "Treat compiler warnings as errors" OFF)
option(TURBO_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TURBO_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; the readers get coverage instrumentation)" OFF)
set(TURBO_STRESS_COUNT 20 CACHE STRING "Random blades meshed by the ctest stress run (stress.random_blades)")

# Sanitizers (issue 11): every target, the library included, so the whole test suite runs under
# them; any report is fatal. Consumers of an installed sanitized library link the runtimes
# through turbo::turbo's interface.
if(TURBO_SANITIZE)
    set(TURBO_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
    add_compile_options(${TURBO_SANITIZER_FLAGS})
    add_link_options(-fsanitize=address,undefined)
    # Line tables are all a sanitizer report needs for its file:line stack; full debug info of
    # the CGAL and Eigen templates in every statically linked test made this build 2.4 GB (CI's
    # RelWithDebInfo; 0.7 GB now), too much for the CI machine's disk. It comes after CMake's
    # -g, so it wins (GCC and clang); a Release build gets line tables where it had none, and a
    # Debug build keeps full debug info.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
        add_compile_options($<$<NOT:$<CONFIG:Debug>>:-gline-tables-only>)
    else()
        add_compile_options($<$<NOT:$<CONFIG:Debug>>:-g1>)
    endif()
endif()
if(TURBO_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
        message(FATAL_ERROR "TURBO_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
    endif()
    # Coverage for libFuzzer on the readers' sources only (libturbo/CMakeLists.txt): on the
    # meshing code its comparison tracing would slow the sanitizer test run many times over.
endif()

add_library(turbo_warnings INTERFACE)
target_compile_options(turbo_warnings INTERFACE -Wall -Wextra -Wpedantic
                       $<$<BOOL:${TURBO_WERROR}>:-Werror>)
# GCC 12 reports a false -Wrestrict inside std::string concatenation at -O2 (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(turbo_warnings INTERFACE -Wno-restrict)
endif()

include(GNUInstallDirs)
add_subdirectory(libturbo)
if(TURBO_BUILD_TOOLS)
    add_subdirectory(tools)
endif()
if(TURBO_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
