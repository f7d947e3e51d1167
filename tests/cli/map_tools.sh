#!/bin/sh
# map_tools.sh BINDIR MESHES TMPDIR MAKE_BAD_STACKS: turbo-map as a user runs it.
set -eu
bin=$1; meshes=$2; dir=$3; make_bad=$4
rm -rf "$dir"; mkdir -p "$dir"
fail() { echo "FAIL: $*"; exit 1; }
# A pipe from turbo-source; every layer set, nodes inside, same bytes whatever the threads.
"$bin/turbo-source" "$meshes/rotor88.blade" --source-span 0 --periodic-angle-limit 60 --rib-smoothing 0 | "$bin/turbo-map" -q --threads 1 >"$dir/piped.om" 2>"$dir/qerr"
grep -q "inverted triangles" "$dir/qerr" || fail "-q silenced the inverted-triangle warning"
"$bin/turbo-source" "$meshes/rotor88.blade" --source-span 0 --periodic-angle-limit 60 --rib-smoothing 0 -o "$dir/source.om"
"$bin/turbo-map" "$dir/source.om" --threads 2 -o "$dir/threads.om" 2>"$dir/err"
cmp "$dir/piped.om" "$dir/threads.om" || fail "thread count changes the output"
grep -q "inverted triangles" "$dir/err" || fail "inverted triangles not reported"
"$bin/turbo-quality" "$dir/piped.om" >"$dir/q.txt"
grep -q "unset" "$dir/q.txt" && fail "a layer is still unset"
"$bin/turbo-quality" --json "$dir/piped.om" | grep -q '"set_layers": 51' || fail "not 51 set layers"
"$bin/turbo-map" "$dir/source.om" --method harmonic -q -o "$dir/harmonic.om"
cmp -s "$dir/piped.om" "$dir/harmonic.om" && fail "the methods give the same bytes"
"$bin/turbo-map" "$dir/source.om" --method patched -o "$dir/patched.om" 2>"$dir/err"
grep -q "inverted" "$dir/err" && fail "patched mapping of rotor88 left inverted triangles"
# Mapping a mapped stack changes nothing.
"$bin/turbo-map" "$dir/piped.om" -q -o "$dir/again.om"
cmp "$dir/piped.om" "$dir/again.om" || fail "remapping a mapped stack changed it"
# Bad input: one line, exit 1, nothing written.
"$make_bad" "$dir"
for bad in no_faces bad_ribs; do
    if "$bin/turbo-map" "$dir/$bad.om" -o "$dir/$bad.out.om" 2>"$dir/err"; then fail "$bad accepted"; fi
    [ "$(wc -l <"$dir/err")" -eq 1 ] || fail "$bad: stderr is not one line: $(cat "$dir/err")"
    [ ! -e "$dir/$bad.out.om" ] || fail "$bad: output left behind"
done
"$bin/turbo-map" "$dir/no_faces.om" -o "$dir/x.om" 2>&1 | grep -q "no source triangulation" || fail "no_faces message"
"$bin/turbo-map" "$dir/bad_ribs.om" -o "$dir/x.om" 2>&1 | grep -q "layer 2: periodic vertices .* inconsistent" || fail "bad_ribs message"
echo ok
