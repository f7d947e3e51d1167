#!/bin/sh
# real_blades.sh TURBO MESHES TMPDIR: the bundled real exports (NASA Rotor 37, every row of the
# Hannover 4.5-stage compressor) and the blade with overlapping section spans mesh at the
# defaults, certified; Rotor 37's repeated endwall points are dropped with one note per curve.
set -eu
turbo=$1; meshes=$2; dir=$3
rm -rf "$dir"; mkdir -p "$dir"
fail() { echo "FAIL: $*"; exit 1; }
"$turbo" mesh "$meshes/rotor37/BladeGen.inf" -o "$dir/r37.cgns" >"$dir/r37.out" 2>"$dir/r37.err" ||
    { cat "$dir/r37.err"; fail "rotor37 did not mesh"; }
[ "$(grep -c 'hub.curve:23: hub points 23, 174 repeat the points before them; dropped' "$dir/r37.err")" = 1 ] ||
    { cat "$dir/r37.err"; fail "rotor37: the hub's note is not printed once"; }
[ "$(grep -c 'shroud.curve:27: shroud points 27, 178 repeat' "$dir/r37.err")" = 1 ] || fail "rotor37: the shroud's note"
[ "$(grep -c 'note:' "$dir/r37.err")" = 2 ] || { cat "$dir/r37.err"; fail "rotor37: other notes"; }
cat "$dir/r37.out" "$dir/r37.err" | grep -q "cells, valid" || fail "rotor37: not certified"
for b in "$meshes"/hannover-4.5-stage/*.inf "$meshes/inclined.blade"; do
    n=$(basename "$b")
    "$turbo" mesh "$b" -o "$dir/$n.om" -q 2>"$dir/$n.err" || { cat "$dir/$n.err"; fail "$n did not mesh"; }
    [ ! -s "$dir/$n.err" ] || { cat "$dir/$n.err"; fail "$n: notes or errors at the defaults"; }
done
rm -rf "$dir"
echo ok
