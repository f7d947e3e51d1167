#!/bin/sh
# consumer.sh BUILD SOURCE TMPDIR: install libturbo and build a project that uses
# find_package(turbo) and links turbo::turbo and turbo::tet.
set -eu
build=$1; src=$2; dir=$3
rm -rf "$dir"
cmake --install "$build" --prefix "$dir/prefix" >/dev/null
cmake -S "$src/tests/consumer" -B "$dir/build" -DCMAKE_PREFIX_PATH="$dir/prefix" >/dev/null
cmake --build "$dir/build" >/dev/null
"$dir/build/consumer"
