#!/bin/sh
# bad_input.sh BINDIR MESHES BADDIR TMPDIR: malformed inputs for every reader, through the real
# tools: the files in tests/bad-input/ (blades, BladeGen folders, OFF layers), and damaged
# copies of a stack the tools write, made here (binary and checksummed). Each must exit with its code (1: bad input) and one line on stderr naming
# the file (and line, where there is one) with the expected fragment, and print nothing on stdout.
set -eu
bin=$1; meshes=$2; bad=$3; dir=$4
rm -rf "$dir"; mkdir -p "$dir"
fail() { echo "FAIL: $*"; exit 1; }
n=0
# expect CODE FRAGMENT TOOL ARGS...: the tool on the malformed input.
expect() {
    code=$1; fragment=$2; shift 2
    rc=0; "$@" >"$dir/out" 2>"$dir/err" </dev/null || rc=$?
    [ $rc -eq "$code" ] || { cat "$dir/err"; fail "exit $rc, expected $code: $*"; }
    [ ! -s "$dir/out" ] || fail "stdout not empty: $*"
    [ "$(wc -l <"$dir/err")" -eq 1 ] || { cat "$dir/err"; fail "stderr is not one line: $*"; }
    grep -qF -- "$fragment" "$dir/err" || { cat "$dir/err"; fail "stderr lacks '$fragment': $*"; }
    n=$((n + 1))
}
blade() { expect 1 "$2" "$bin/turbo-blade" --info "$1"; }
stack() { expect 1 "$2" "$bin/turbo-quality" "$1"; }
B=$meshes/rotor88.blade
d=$dir
# .blade: small files.
blade "$bad/blade_empty.blade" "blade_empty.blade: empty file"
blade "$bad/blade_truncated.blade" "blade_truncated.blade:13: expected 3 numbers"
blade "$bad/blade_garbage.blade" "blade_garbage.blade:1: binary data"
blade "$bad/blade_onlyheader.blade" "units missing"
# .blade: a valid small blade with one thing wrong (made by tests/bad-input/regenerate.sh).
for f in version:"blade_version.blade:1: unsupported libturbo-blade format version '9'" \
         magic:"blade_magic.blade:1: not a libturbo blade file" \
         units:"blade_units.blade:4: unknown length unit 'furlong'" nounits:"blade_nounits.blade: units missing" \
         nan:"blade_nan.blade:7: 'nan' is not a finite number" inf:"blade_inf.blade:7: 'inf' is not a finite number" \
         count0:"blade_count0.blade:5: the blade count must be a whole number >= 1" \
         countfrac:"blade_countfrac.blade:5: the blade count must be" \
         hugecount:"blade_hugecount.blade:50: expected 3 numbers (x y z), got 'section 37 at 50 % span'" \
         negcount:"blade_negcount.blade:12: expected a positive whole number for the point count" \
         toofew:"blade_toofew.blade:15: unknown keyword" \
         hub_above:"blade_hub_above.blade:6: the hub curve lies above the shroud curve" \
         short:"blade_short.blade:14: expected 3 numbers (x y z), got '1 2'" \
         long:"blade_long.blade:14: expected 3 numbers (x y z), got '1 2 3 4'" \
         selfcross:"blade_selfcross.blade:13: section 1 (at 0 % span) intersects itself" \
         crossing:"blade_crossing.blade:51: section 2 (at 50 % span) crosses section 1 (at 0 % span)" \
         nospan:"blade_nospan.blade:51: section 2 (at 50 % span) lies at 50 % span: the blade can be extended by at most 5 %"; do
    blade "$bad/blade_${f%%:*}.blade" "${f#*:}"
done
mkdir -p "$d/dir.blade"; blade "$d/dir.blade" "dir.blade: is a directory"
blade "$d/nothere.blade" "nothere.blade: cannot open"
# BladeGen .inf and its curve files: a folder each.
for f in missing:"inf_missing/BladeGen.inf:8: Hub Data File" units:"inf_units/BladeGen.inf:5: unknown length unit 'LEAGUES'" \
         axis:"inf_axis/BladeGen.inf:2: unknown axis of rotation 'Q'" empty:"inf_empty/profile.curve: no points in the curve file" \
         garbage:"inf_garbage/shroud.curve:1: binary data" nan:"inf_nan/profile.curve:2: 'nan' is not a finite number" \
         splitter:"inf_splitter/BladeGen.inf:4: blade sets with splitter blades are not supported" \
         nokey:"inf_nokey/BladeGen.inf: 'Geometry Units:' is missing"; do
    blade "$bad/inf_${f%%:*}/BladeGen.inf" "${f#*:}"
done
# .off layers.
for f in coff:"neither a libturbo stack (.om) nor an OFF mesh" header_only:"truncated: expected the vertex count" \
         index_range:"off_index_range.off:6: expected a vertex index, got '5'" negative_index:"off_negative_index.off:6: expected a vertex index, got '-1'" \
         nan:"off_nan.off:4: 'nan' is not a finite number" inf:"off_inf.off:4: 'inf' is not a finite number" \
         huge_count:"off_huge_count.off:2: expected the vertex count" missing_face:"truncated: expected a face's vertex count" \
         missing_vertex:"truncated: expected a coordinate" bad_count:"off_bad_count.off:2: expected the vertex count, got 'three'" \
         degenerate_face:"off_degenerate_face.off:6: face 0 names vertex 0 twice"; do
    stack "$bad/off_${f%%:*}.off" "${f#*:}"
done
# .om stacks: a valid one damaged.
"$bin/turbo" mesh "$meshes/cascade.blade" --layers 3 --add 0 -q -o "$d/good.om"
: >"$d/empty.om"; stack "$d/empty.om" "empty.om: neither a libturbo stack (.om) nor an OFF mesh"
head -c 5000 "$d/good.om" >"$d/truncated.om"; stack "$d/truncated.om" "truncated.om: not a libturbo stack"
cp "$bad/blade_garbage.blade" "$d/garbage.om"; stack "$d/garbage.om" "garbage.om: neither a libturbo stack"
cp "$B" "$d/text.om"; stack "$d/text.om" "text.om: neither a libturbo stack"
{ printf 'XX'; tail -c +3 "$d/good.om"; } >"$d/magic.om"; stack "$d/magic.om" "magic.om: neither a libturbo stack"
size=$(wc -c <"$d/good.om")
{ head -c $((size / 2)) "$d/good.om"; printf '\377\377\377\377\377\377\377\377'; tail -c +$((size / 2 + 9)) "$d/good.om"; } >"$d/corrupt.om"
stack "$d/corrupt.om" "corrupt.om: the stack's checksum does not match"
{ head -c 8 "$d/good.om"; printf '\377\377\377\377\377\377\377\377'; tail -c +17 "$d/good.om"; } >"$d/hugecount.om"
stack "$d/hugecount.om" "hugecount.om:"
mkdir -p "$d/dir.om"; stack "$d/dir.om" "dir.om: is a directory"
# The same through tools that read a stack by its path (read_stack_file), and from stdin.
expect 1 "dir.om: is a directory" "$bin/turbo-convert" -i "$d/dir.om" -o "$d/x.om"
expect 1 "corrupt.om: the stack's checksum does not match" "$bin/turbo-extrude" "$d/corrupt.om" -o "$d/x.vtu"
expect 1 "truncated.om: not a libturbo stack" "$bin/turbo-map" "$d/truncated.om" -o "$d/x.om"
expect 1 "<stdin>: the stack's checksum does not match" sh -c "'$bin/turbo-convert' -o '$d/x.om' <'$d/corrupt.om'"
[ ! -e "$d/x.om" ] && [ ! -e "$d/x.vtu" ] || fail "output left behind for a bad stack"
# A crafted stack with a valid checksum and a halfedge's face out of range (made by fuzz_om).
stack "$bad/om_crafted_index.om" "om_crafted_index.om: corrupt .om stack at byte 8850: a halfedge's face out of range"
[ $n -ge 40 ] || fail "only $n malformed inputs"
echo "ok: $n malformed inputs refused"
