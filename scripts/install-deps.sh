#!/bin/sh
# Installs the Debian 12 packages libturbo is built, tested and run with (as root).
# Needed to build: cmake ninja-build g++ pkg-config and the -dev packages; the rest are the
# readers the tests check the written meshes with (Gmsh, cgnscheck, VTK, OpenFOAM), the
# sanitizer build (clang, its runtime) and the format check (clang-format).
set -eu
export DEBIAN_FRONTEND=noninteractive
apt-get update
apt-get install -y cmake ninja-build g++ pkg-config libopenmesh-dev libeigen3-dev \
    libboost-program-options-dev libgtest-dev libcgal-dev libgmp-dev libmpfr-dev libtet1.5-dev \
    libcairo2-dev libbenchmark-dev libcgns-dev cgns-convert gmsh python3-vtk9 openfoam \
    clang libclang-rt-14-dev clang-format
