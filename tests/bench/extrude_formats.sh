#!/bin/sh
# extrude_formats.sh BINDIR STACK.om [TMPDIR]: a timed tool run (not a test): turbo-extrude of
# STACK in every format, hybrid and --tets; prints the stage times and bytes per node.
#   tests/bench/extrude_formats.sh build/tools build/rotor88.om
set -eu
bin=$1; stack=$2; dir=${3:-$(mktemp -d)}
mkdir -p "$dir"
printf '%-6s %-5s %8s %9s %9s %9s %12s %8s\n' mode format nodes extrude check write bytes bytes/node
for mode in hybrid tets; do
    flag=; [ $mode = tets ] && flag=--tets
    for f in vtu msh cgns su2; do
        out=$dir/bench.$f
        "$bin/turbo-extrude" "$stack" -o "$out" $flag --threads 2 -v 2>"$dir/log"
        nodes=$(sed -n 's/^turbo-extrude: \([0-9]*\) nodes.*/\1/p' "$dir/log")
        times=$(sed -n 's/^turbo-extrude: read .* s, extrude \([0-9.]*\) s, check \([0-9.]*\) s, write \([0-9.]*\) s$/\1 \2 \3/p' "$dir/log")
        bytes=$(cat "$out" $( [ $f = vtu ] && echo "$dir/bench.patches.vtp") | wc -c)
        set -- $times
        printf '%-6s %-5s %8s %8ss %8ss %8ss %12s %8.1f\n' $mode $f "$nodes" "$1" "$2" "$3" "$bytes" "$(echo "$bytes / $nodes" | bc -l)"
    done
done
