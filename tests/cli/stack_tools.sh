#!/bin/sh
# stack_tools.sh BINDIR MESHES TMPDIR: the stack tools chained as a user chains them.
set -eu
bin=$1; meshes=$2; dir=$3
rm -rf "$dir"; mkdir -p "$dir"
fail() { echo "FAIL: $*"; exit 1; }
# A pipe and a file give the same bytes; a .om -> .om conversion is a lossless copy.
"$bin/turbo-source" "$meshes/rotor88.blade" | "$bin/turbo-convert" -o "$dir/piped.om"
"$bin/turbo-source" "$meshes/rotor88.blade" -o "$dir/direct.om"
cmp "$dir/piped.om" "$dir/direct.om" || fail "pipe and file differ"
"$bin/turbo-quality" "$dir/direct.om" >"$dir/q.txt"
grep -q "0 inverted" "$dir/q.txt" || fail "inverted source triangles"
grep -q "0 invalid quads" "$dir/q.txt" || fail "invalid O-grid quads"
grep -q "periodic error 0" "$dir/q.txt" || fail "periodic error"
[ "$(grep -c unset "$dir/q.txt")" -eq 50 ] || fail "expected 50 unset layers"
"$bin/turbo-quality" --json <"$dir/direct.om" | grep -q '"set_layers": 1' || fail "json"
# One layer as OFF, scored by turbo-quality too.
"$bin/turbo-convert" -i "$dir/direct.om" --layer 25 -o "$dir/hub.off"  # the source layer (mid-span)
head -1 "$dir/hub.off" | grep -q '^OFF$' || fail "OFF header"
"$bin/turbo-quality" "$dir/hub.off" | grep -q ", 0 inverted" || fail "OFF quality"
# Refusals leave nothing behind.
if "$bin/turbo-convert" -i "$dir/direct.om" --layer 3 -o "$dir/unset.off" 2>"$dir/err"; then fail "unset layer written"; fi
grep -q "unset" "$dir/err" || fail "unset message"
[ ! -e "$dir/unset.off" ] || fail "partial OFF left behind"
mkdir "$dir/all"
if "$bin/turbo-convert" -i "$dir/direct.om" --all-layers "$dir/all" 2>/dev/null; then fail "all layers of an unmapped stack"; fi
[ -z "$(ls -A "$dir/all")" ] || fail "files left in --all-layers folder"
if "$bin/turbo-source" "$meshes/rotor88.blade" --first-cell 0.05 -o "$dir/fold.om" 2>"$dir/err"; then fail "accepted a fat O-grid"; fi
[ ! -e "$dir/fold.om" ] || fail "partial stack left behind"
# Pictures.
"$bin/turbo-plot" -i "$dir/direct.om" -o "$dir/p.png" --layers hub,mid,tip --width 600 --height 300
[ -s "$dir/p.png" ] || fail "no picture"
"$bin/turbo-plot" -i "$dir/direct.om" -o "$dir/p.svg" --layers 0 --two-pitches --width 300 --height 300
grep -q "<svg" "$dir/p.svg" || fail "no SVG"
# Profiles with a reference line, a label too long for half the picture (cut short with "...")
# and one not UTF-8 (its bad bytes drawn as '?'; Cairo would draw nothing after it): every
# glyph starts inside the picture, and there are glyphs after the bad label's.
"$bin/turbo-plot" --profile "$dir/direct.om" "$dir/direct.om" "$dir/direct.om" \
    --label "a label longer than the four hundred pixels the legend once had, and then some more" \
    --label "$(printf 'bad \377\376 bytes')" --label c --reference 0.35:target -o "$dir/prof.svg" --width 900 --height 400
grep -q "<svg" "$dir/prof.svg" || fail "no profile picture"
# inside SVG WIDTH MIN: at least MIN glyphs, each starting left of WIDTH.
inside() {
    glyphs=$(grep -o '<use[^>]* x="[0-9.]*"' "$1" | sed 's/.* x="\([0-9.]*\)"/\1/')
    [ "$(echo "$glyphs" | wc -l)" -ge "$3" ] || fail "too few glyphs in $1"
    echo "$glyphs" | awk -v w="$2" '$1 >= w { bad = 1 } END { exit bad }' || fail "a legend entry runs off $1"
}
inside "$dir/prof.svg" 900 100
# Curves from a table (the scaling benchmark's picture; a column name too long for its legend),
# and a bad table refused by line.
printf '# a comment\nnodes total stage_with_a_name_much_longer_than_half_of_a_picture_five_hundred_pixels_wide\n1e5 5.5 2\n1e6 9.25 4\n1e7 20 8\n' >"$dir/t.tsv"
"$bin/turbo-plot" --curves "$dir/t.tsv" --log-x --x-label nodes --y-label us -o "$dir/c.svg" --width 500 --height 300
grep -q "<svg" "$dir/c.svg" || fail "no curves picture"
inside "$dir/c.svg" 500 20
printf 'nodes total\n1e5 5.5\n1e6 x\n' >"$dir/bad.tsv"
if "$bin/turbo-plot" --curves "$dir/bad.tsv" -o "$dir/bad.svg" 2>"$dir/err"; then fail "accepted a bad table"; fi
grep -q "bad.tsv:3: 'x' is not a number" "$dir/err" || fail "bad table: $(cat "$dir/err")"
[ ! -e "$dir/bad.svg" ] || fail "picture left behind for a bad table"
printf 'nodes total\n0 5.5\n' >"$dir/zero.tsv"
if "$bin/turbo-plot" --curves "$dir/zero.tsv" --log-x -o "$dir/zero.svg" 2>"$dir/err"; then fail "accepted 0 on a log axis"; fi
grep -q "positive on a log axis" "$dir/err" || fail "log axis: $(cat "$dir/err")"
printf 'x y\n1 -1e16\n2 -9999999999999998\n' >"$dir/flat.tsv"  # no drawable range: an error, not a hang
if timeout 20 "$bin/turbo-plot" --curves "$dir/flat.tsv" -o "$dir/flat.svg" 2>"$dir/err"; then fail "accepted an undrawable range"; fi
grep -q "span no drawable range" "$dir/err" || fail "undrawable range: $(cat "$dir/err")"
printf '1 2\n3 4\n' >"$dir/nohead.tsv"
if "$bin/turbo-plot" --curves "$dir/nohead.tsv" -o "$dir/nohead.svg" 2>"$dir/err"; then fail "accepted a table without a header"; fi
grep -q "nohead.tsv:1: expected a header" "$dir/err" || fail "no header: $(cat "$dir/err")"
printf 'x y\n1 5\n' >"$dir/one.tsv"  # one point, all values equal: drawn
"$bin/turbo-plot" --curves "$dir/one.tsv" --log-x -o "$dir/one.svg" || fail "one point"
echo ok
