#!/bin/sh
# bad_input.sh BINDIR MESHES BADDIR TMPDIR: malformed inputs for every reader, through the real
# tools: the small ones are files in tests/bad-input/, the ones derived from a valid blade or
# stack are made here. Each must exit with its code (1: bad input) and one line on stderr naming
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
# .blade: a valid blade with one thing wrong.
sed '1s/.*/libturbo-blade 9/' "$B" >"$d/version.blade"; blade "$d/version.blade" "version.blade:1: unsupported libturbo-blade format version '9'"
sed '1s/.*/notablade 1/' "$B" >"$d/magic.blade"; blade "$d/magic.blade" "magic.blade:1: not a libturbo blade file"
sed 's/^units m/units furlong/' "$B" >"$d/units.blade"; blade "$d/units.blade" "units.blade:4: unknown length unit 'furlong'"
grep -v '^units' "$B" >"$d/nounits.blade"; blade "$d/nounits.blade" "nounits.blade: units missing"
sed '7s/^[^ ]*/nan/' "$B" >"$d/nan.blade"; blade "$d/nan.blade" "nan.blade:7: 'nan' is not a finite number"
sed '7s/^[^ ]*/inf/' "$B" >"$d/inf.blade"; blade "$d/inf.blade" "inf.blade:7: 'inf' is not a finite number"
sed 's/^annular 50/annular 0/' "$B" >"$d/count0.blade"; blade "$d/count0.blade" "count0.blade:5: the blade count must be a whole number >= 1"
sed 's/^annular 50/annular 2.5/' "$B" >"$d/countfrac.blade"; blade "$d/countfrac.blade" "countfrac.blade:5: the blade count must be"
sed '12s/218/99999999999/' "$B" >"$d/hugecount.blade"; blade "$d/hugecount.blade" "hugecount.blade:"
sed '12s/218/-5/' "$B" >"$d/negcount.blade"; blade "$d/negcount.blade" "negcount.blade:12: expected a positive whole number for the point count"
sed '12s/218/2/' "$B" >"$d/toofew.blade"; blade "$d/toofew.blade" "toofew.blade:15: unknown keyword"
sed '7s/.*/-0.3 3/;8s/.*/0.3 3/' "$B" >"$d/hub_above.blade"; blade "$d/hub_above.blade" "hub_above.blade:6: the hub curve lies above the shroud curve"
sed '13s/.*/0.5 0.5 0.5/;14s/.*/0.5 0.5 0.5/' "$B" >"$d/duplicate.blade"; blade "$d/duplicate.blade" "duplicate.blade:13: section 1 (at 0 % span): point 2 repeats the point before it"
awk 'NR==14{print "1 2"; next} {print}' "$B" >"$d/short.blade"; blade "$d/short.blade" "short.blade:14: expected 3 numbers (x y z), got '1 2'"
awk 'NR==14{print "1 2 3 4"; next} {print}' "$B" >"$d/long.blade"; blade "$d/long.blade" "long.blade:14: expected 3 numbers (x y z), got '1 2 3 4'"
awk 'NR==41{a=$0; next} NR==151{print; print a; next} {print}' "$B" >"$d/selfcross.blade"; blade "$d/selfcross.blade" "selfcross.blade:13: section 1 (at 0 % span) intersects itself"
mkdir -p "$d/dir.blade"; blade "$d/dir.blade" "dir.blade: is a directory"
blade "$d/nothere.blade" "nothere.blade: cannot open"
# BladeGen .inf and its curve files.
inf() {  # inf NAME: a copy of the bundled export to break
    rm -rf "$d/$1"; cp -r "$meshes/bladegen-rotor88" "$d/$1"; echo "$d/$1"
}
x=$(inf inf_missing); rm "$x/hub.curve"; blade "$x/BladeGen.inf" "BladeGen.inf:8: Hub Data File"
x=$(inf inf_units); sed -i 's/Geometry Units: MM/Geometry Units: LEAGUES/' "$x/BladeGen.inf"; blade "$x/BladeGen.inf" "BladeGen.inf:5: unknown length unit 'LEAGUES'"
x=$(inf inf_axis); sed -i 's/Axis of Rotation: X/Axis of Rotation: Q/' "$x/BladeGen.inf"; blade "$x/BladeGen.inf" "BladeGen.inf:2: unknown axis of rotation 'Q'"
x=$(inf inf_empty); : >"$x/profile.curve"; blade "$x/BladeGen.inf" "profile.curve: no points in the curve file"
x=$(inf inf_garbage); head -c 2000 "$bad/blade_garbage.blade" >"$x/shroud.curve"; blade "$x/BladeGen.inf" "shroud.curve:1: binary data"
x=$(inf inf_nan); awk 'done != 1 && /^ *-?[0-9]/ {sub(/^ *-?[0-9][0-9.eE+-]*/, "nan"); done = 1} {print}' "$x/profile.curve" >"$x/p" && mv "$x/p" "$x/profile.curve"
blade "$x/BladeGen.inf" "profile.curve:2: 'nan' is not a finite number"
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
[ $n -ge 40 ] || fail "only $n malformed inputs"
echo "ok: $n malformed inputs refused"
