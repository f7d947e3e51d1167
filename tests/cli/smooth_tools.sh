#!/bin/sh
# smooth_tools.sh BINDIR MESHES TMPDIR: turbo-smooth as a user runs it.
set -eu
bin=$1; meshes=$2; dir=$3
rm -rf "$dir"; mkdir -p "$dir"
fail() { echo "FAIL: $*"; exit 1; }
# The pipe of the paper's method so far: the smoothed stack has no inverted triangle although
# the mapping left some, and its periodic pairs are exact.
"$bin/turbo-source" "$meshes/rotor88.blade" --source-span 0 --periodic-angle-limit 60 --rib-smoothing 0 | "$bin/turbo-map" -q 2>/dev/null | "$bin/turbo-smooth" --threads 1 >"$dir/piped.om" 2>"$dir/err"
[ ! -s "$dir/err" ] || fail "smoothing rotor88 reported: $(cat "$dir/err")"
"$bin/turbo-quality" --json "$dir/piped.om" >"$dir/q.json"
grep -q '"inverted": 0,' "$dir/q.json" || fail "inverted triangles after smoothing"
grep -q '"inverted": [1-9]' "$dir/q.json" && fail "inverted triangles after smoothing"
# Same bytes for any thread count and from run to run.
"$bin/turbo-source" "$meshes/rotor88.blade" --source-span 0 --periodic-angle-limit 60 --rib-smoothing 0 | "$bin/turbo-map" -q -o "$dir/mapped.om" 2>/dev/null
"$bin/turbo-smooth" "$dir/mapped.om" --threads 2 -o "$dir/threads.om"
cmp "$dir/piped.om" "$dir/threads.om" || fail "thread count changes the output"
"$bin/turbo-smooth" "$dir/mapped.om" -o "$dir/again.om"
cmp "$dir/piped.om" "$dir/again.om" || fail "two runs differ"
# Options change what moves.
"$bin/turbo-smooth" "$dir/mapped.om" --no-periodic --no-slide -o "$dir/fixed.om"
cmp -s "$dir/piped.om" "$dir/fixed.om" && fail "--no-periodic --no-slide changed nothing"
"$bin/turbo-smooth" "$dir/mapped.om" --iterations 0 -q -o "$dir/none.om" 2>"$dir/err"
grep -q "36 inverted triangles remain on 24 layers" "$dir/err" || fail "-q silenced the inverted-triangle note"
cmp "$dir/mapped.om" "$dir/none.om" || fail "--iterations 0 changed the stack"
# An unmapped stack: its set layer is smoothed, the others are reported.
"$bin/turbo-source" "$meshes/rotor88.blade" --source-span 0 --periodic-angle-limit 60 --rib-smoothing 0 -o "$dir/source.om"
"$bin/turbo-smooth" "$dir/source.om" -q -o "$dir/source_s.om" 2>"$dir/err"
grep -q "50 layers have no interior nodes" "$dir/err" || fail "unset layers not reported"
# A planar OFF mesh: a perturbed 6 x 6 grid, one node pushed across its neighbour.
awk 'BEGIN { n = 6; print "OFF"; print n * n, 2 * (n - 1) * (n - 1), 0;
    for (j = 0; j < n; j++) for (i = 0; i < n; i++) {
        x = i; y = j;
        if (i > 0 && j > 0 && i < n - 1 && j < n - 1) { x += 0.3 * sin(7 * i + 3 * j); y += 0.3 * cos(5 * i - 2 * j) }
        if (i == 2 && j == 2) x += 1.3
        print x, y, 0 }
    for (j = 0; j < n - 1; j++) for (i = 0; i < n - 1; i++) {
        a = i + n * j; print 3, a, a + 1, a + n + 1; print 3, a, a + n + 1, a + n } }' >"$dir/grid.off"
"$bin/turbo-quality" "$dir/grid.off" >"$dir/q0.txt"
"$bin/turbo-smooth" "$dir/grid.off" -v -o "$dir/grid_s.off" 2>"$dir/err"
grep -q "inverted [1-9][0-9]* -> 0" "$dir/err" || fail "the planar mesh was not untangled: $(cat "$dir/err")"
"$bin/turbo-smooth" <"$dir/grid.off" >"$dir/grid_stdout.off"
cmp "$dir/grid_s.off" "$dir/grid_stdout.off" || fail "stdin/stdout differs from files"
# Boundary vertex lines and the faces are unchanged.
for l in 3 4 5 6 7 8 9 14 15 20 21 26 27 32 33 34 35 36 37 38; do  # vertex v on line v + 3
    [ "$(sed -n "${l}p" "$dir/grid.off")" = "$(sed -n "${l}p" "$dir/grid_s.off")" ] || fail "boundary line $l moved"
done
[ "$(sed -n '39,$p' "$dir/grid.off")" = "$(sed -n '39,$p' "$dir/grid_s.off")" ] || fail "faces changed"
# Bad input: one line naming the problem, exit 1, nothing written.
check() {  # FILE PATTERN
    if "$bin/turbo-smooth" "$1" -o "$dir/out.off" >"$dir/out" 2>"$dir/err"; then fail "$1 accepted"; fi
    [ "$(wc -l <"$dir/err")" -eq 1 ] || fail "$1: stderr is not one line: $(cat "$dir/err")"
    grep -q -- "$2" "$dir/err" || fail "$1: message lacks '$2': $(cat "$dir/err")"
    [ ! -e "$dir/out.off" ] || fail "$1: output left behind"
}
bad=$meshes/../tests/bad-input
check "$bad/smooth_quad.off" "smooth_quad.off: face 0 has 4 vertices"
check "$bad/smooth_nan.off" "smooth_nan.off:4: 'nan' is not a finite number"
check "$bad/smooth_edge3.off" "smooth_edge3.off: face 2: edge 0-1 is also in face 0"
check "$bad/smooth_bowtie.off" "smooth_bowtie.off: vertex 0 is not manifold"
check "$bad/smooth_nonplanar.off" "smooth_nonplanar.off: vertex 2 is off the plane"
check "$bad/smooth_index.off" "smooth_index.off:6: expected a vertex index"
check "$meshes/rotor88.blade" "neither a libturbo stack"
check "$meshes" "is a directory"
echo ok
