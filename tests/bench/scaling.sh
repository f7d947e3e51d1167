#!/bin/bash
# scaling.sh BINDIR MESHES OUTDIR [SIZES [REPEATS]]: a timed tool run (not a test): rotor88 from the blade
# file to a written .cgns at growing sizes (`turbo mesh --add 0 --threads 2 --timings --no-measures`, no node
# insertion). Writes OUTDIR/scaling.tsv (nodes, then microseconds per node: in
# all and by stage), OUTDIR/memory.tsv (nodes, peak MB) and OUTDIR/scaling.png (turbo-plot
# --curves), and prints a Markdown table: nodes, wall, per node, peak memory, stage seconds.
# SIZES: how many of the sizes below to run, smallest first (default all four; the last, 10
# million nodes, takes one to two minutes and 2 GB). REPEATS: runs per size, the fastest
# reported (default 1; on a shared or virtual machine take 3 or more, since its speed varies
# from minute to minute).
#   tests/bench/scaling.sh build/tools meshes /tmp/scaling 4 3
set -eu
bin=$1; meshes=$2; dir=$3; count=${4:-4}; repeats=${5:-1}
mkdir -p "$dir"
sizes=("51 120x10 480" "101 200x16 4000" "141 300x20 12000" "201 400x24 40000")
printf '# microseconds per node, blade file to .cgns (turbo mesh --add 0 --threads 2)\nnodes total source mapping+smoothing swapping+relaxation+polish extrusion+writing\n' >"$dir/scaling.tsv"
printf '# peak memory, MB\nnodes peak_MB\n' >"$dir/memory.tsv"
printf '| layers, O-grid, source nodes | nodes | wall | per node | peak memory | source / mapping + smoothing / swapping + relaxation + polish / extrusion + writing |\n| --- | --- | --- | --- | --- | --- |\n'
for size in "${sizes[@]:0:$count}"; do
    read -r layers ogrid source <<<"$size"
    wall=
    for ((r = 0; r < repeats; ++r)); do
        start=$(date +%s.%N)
        "$bin/turbo" mesh "$meshes/rotor88.blade" --layers "$layers" --ogrid "$ogrid" --growth 1.1 --first-cell 0.0005 \
            --source-nodes "$source" --add 0 --threads 2 --timings --no-measures -o "$dir/scaling.cgns" 2>"$dir/run"
        end=$(date +%s.%N)
        w=$(echo "$end - $start" | bc -l)
        if [ -z "$wall" ] || [ "$(echo "$w < $wall" | bc -l)" = 1 ]; then
            wall=$w
            mv "$dir/run" "$dir/err"
        fi
    done
    nodes=$(sed -n 's/.* = \([0-9]*\) nodes$/\1/p' "$dir/err")
    peak=$(sed -n 's/.*peak memory \([0-9.]*\) MB.*/\1/p' "$dir/err")
    stage() { sed -n "s/^  $1  *\([0-9.]*\) s .*/\1/p" "$dir/err"; }
    s_source=$(stage source); s_advance=$(stage advance); s_swap=$(stage swap)
    s_out=$(echo "$(stage extrude) + $(stage write)" | bc -l)
    us() { printf "%.3f" "$(echo "1000000 * $1 / $nodes" | bc -l)"; }
    printf '%s %s %s %s %s %s\n' "$nodes" "$(us "$wall")" "$(us "$s_source")" "$(us "$s_advance")" "$(us "$s_swap")" "$(us "$s_out")" >>"$dir/scaling.tsv"
    printf '%s %s\n' "$nodes" "$peak" >>"$dir/memory.tsv"
    printf '| %s, %s, %s | %s | %.2f s | %.1f us | %s MB | %s / %s / %s / %.2f s |\n' "$layers" "$ogrid" "$source" "$nodes" "$wall" \
        "$(us "$wall")" "$peak" "$s_source" "$s_advance" "$s_swap" "$s_out"
done
rm -f "$dir/scaling.cgns" "$dir/run"
"$bin/turbo-plot" --curves "$dir/scaling.tsv" --log-x --x-label "nodes" --y-label "microseconds per node" \
    --title "rotor88, blade file to CGNS without node insertion, 2 threads: time per node by stage" \
    --width 1100 --height 600 -o "$dir/scaling.png"
