#!/bin/sh
# consumer.sh BUILD SOURCE TMPDIR: install libturbo and build a project that uses
# find_package(turbo) and links turbo::turbo and turbo::tet. Its mesh of rotor88 through the
# public pipeline must be turbo mesh's, byte for byte; the README's library snippet must build
# and run.
set -eu
build=$1; src=$2; dir=$3
fail() { echo "consumer.sh: $*" >&2; exit 1; }
rm -rf "$dir"
mkdir -p "$dir/run"
cmake --install "$build" --prefix "$dir/prefix" >/dev/null
awk '/^```cpp/ {f = 1; next} f && /^```/ {exit} f' "$src/README.md" >"$dir/readme.cpp"
[ -s "$dir/readme.cpp" ] || fail "no \`\`\`cpp block in README.md"
cmake -S "$src/tests/consumer" -B "$dir/build" -DCMAKE_PREFIX_PATH="$dir/prefix" -DREADME_SNIPPET="$dir/readme.cpp" >/dev/null
cmake --build "$dir/build" >/dev/null
"$dir/build/consumer" "$src/meshes/rotor88.blade" "$dir/consumer.om"
"$build/tools/turbo" mesh "$src/meshes/rotor88.blade" -q -o "$dir/turbo.om"
cmp "$dir/consumer.om" "$dir/turbo.om" || fail "the public pipeline's stack differs from turbo mesh's"
# The snippet reads meshes/rotor88.blade and writes rotor88.cgns where it runs.
ln -s "$src/meshes" "$dir/run/meshes"
(cd "$dir/run" && "$dir/build/readme_snippet") || fail "the README's snippet failed"
[ -s "$dir/run/rotor88.cgns" ] || fail "the README's snippet wrote no rotor88.cgns"
echo "consumer.sh: the public pipeline's rotor88 stack is turbo mesh's, byte for byte; the README's snippet built and ran"
rm -rf "$dir"
