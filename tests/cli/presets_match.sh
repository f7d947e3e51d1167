#!/bin/sh
# presets_match.sh TOOL MESHES TMPDIR: the committed blades are what the tool writes, and the
# output is the same bytes run to run, to a file or to stdout.
set -eu
tool=$1; meshes=$2; dir=$3
rm -rf "$dir"; mkdir -p "$dir"
for p in rotor88 flared cascade; do
    "$tool" --preset "$p" -o "$dir/$p.blade"
    "$tool" --preset "$p" >"$dir/$p.stdout.blade"
    cmp "$dir/$p.blade" "$meshes/$p.blade"
    cmp "$dir/$p.blade" "$dir/$p.stdout.blade"
done
echo ok
