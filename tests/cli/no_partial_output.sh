#!/bin/sh
# no_partial_output.sh TOOL TMPDIR: a failed run leaves no file behind and keeps an existing one.
set -u
tool=$1; dir=$2
rm -rf "$dir"; mkdir -p "$dir"
"$tool" --preset no-such-preset -o "$dir/out.blade" 2>/dev/null && { echo "FAIL: succeeded"; exit 1; }
[ -e "$dir/out.blade" ] && { echo "FAIL: left $dir/out.blade"; exit 1; }
echo keep >"$dir/keep.blade"
"$tool" --preset no-such-preset -o "$dir/keep.blade" 2>/dev/null
[ "$(cat "$dir/keep.blade")" = keep ] || { echo "FAIL: truncated an existing file"; exit 1; }
[ -z "$(ls -A "$dir" | grep -v '^keep.blade$')" ] || { echo "FAIL: left files: $(ls -A "$dir")"; exit 1; }
echo ok
