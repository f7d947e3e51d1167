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
