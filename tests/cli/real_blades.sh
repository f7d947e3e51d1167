#!/bin/sh
# real_blades.sh TURBO QUALITY MESHES TMPDIR: the bundled real exports (NASA Rotor 37, every row
# of the Hannover 4.5-stage compressor) and the blade with overlapping section spans mesh at the
# defaults, certified; Rotor 37's repeated endwall points are dropped with one note per curve;
# the real rows' periodic ribs turn by at most 15 degrees at a node.
set -eu
turbo=$1; quality=$2; meshes=$3; dir=$4
rm -rf "$dir"; mkdir -p "$dir"
fail() { echo "FAIL: $*"; exit 1; }
"$turbo" mesh "$meshes/rotor37/BladeGen.inf" -o "$dir/r37.cgns" >"$dir/r37.out" 2>"$dir/r37.err" ||
    { cat "$dir/r37.err"; fail "rotor37 did not mesh"; }
[ "$(grep -c 'hub.curve:23: hub points 23, 174 repeat the points before them; dropped' "$dir/r37.err")" = 1 ] ||
    { cat "$dir/r37.err"; fail "rotor37: the hub's note is not printed once"; }
[ "$(grep -c 'shroud.curve:27: shroud points 27, 178 repeat' "$dir/r37.err")" = 1 ] || fail "rotor37: the shroud's note"
[ "$(grep -c 'note:' "$dir/r37.err")" = 2 ] || { cat "$dir/r37.err"; fail "rotor37: other notes"; }
cat "$dir/r37.out" "$dir/r37.err" | grep -q "cells, valid" || fail "rotor37: not certified"
"$turbo" mesh "$meshes/rotor37/BladeGen.inf" -o "$dir/r37.om" -q
for b in "$meshes"/hannover-4.5-stage/*.inf "$meshes/inclined.blade"; do
    n=$(basename "$b")
    "$turbo" mesh "$b" -o "$dir/$n.om" -q 2>"$dir/$n.err" || { cat "$dir/$n.err"; fail "$n did not mesh"; }
    [ ! -s "$dir/$n.err" ] || { cat "$dir/$n.err"; fail "$n: notes or errors at the defaults"; }
done
# The real rows' periodic ribs are smooth curves: no turn beyond 15 degrees at a node.
for s in "$dir"/*.inf.om "$dir/r37.om"; do
    turn=$("$quality" "$s" | sed -n 's/.*periodic rib turning at most \([0-9.]*\) deg.*/\1/p')
    [ -n "$turn" ] || fail "$s: turbo-quality gives no rib turning"
    awk -v t="$turn" 'BEGIN { exit !(t <= 15.0) }' || fail "$s: a periodic rib turns by $turn degrees"
done
rm -rf "$dir"
echo ok
