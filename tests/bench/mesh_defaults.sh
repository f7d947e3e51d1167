#!/bin/bash
# mesh_defaults.sh BINDIR MESHES [REPEATS] [TMPDIR]: a timed tool run (not a test): `turbo mesh`
# at its defaults (the paper's resolution) on each bundled blade and the BladeGen import, REPEATS
# times (default 3), at the default thread count (the cores available, at most 8; printed);
# prints the fastest and slowest wall time, the last run's stage times (--timings) and its final
# row (min tau, angles).
#   tests/bench/mesh_defaults.sh build/tools meshes 3
set -eu
bin=$1; meshes=$2; repeats=${3:-3}; dir=${4:-$(mktemp -d)}
mkdir -p "$dir"
echo "threads: the default, $(nproc) cores available"
printf '| blade | nodes | wall time: fastest .. slowest of %s | stages (last run) | MS + ES + NI |\n| --- | --- | --- | --- | --- |\n' "$repeats"
for blade in "$meshes/rotor88.blade" "$meshes/flared.blade" "$meshes/cascade.blade" "$meshes/bladegen-rotor88/BladeGen.inf"; do
    fast=; slow=
    for _ in $(seq "$repeats"); do
        start=$(date +%s.%N)
        "$bin/turbo" mesh "$blade" --timings -o "$dir/bench.om" >"$dir/out" 2>"$dir/err"
        end=$(date +%s.%N)
        t=$(echo "$end - $start" | bc -l)
        if [ -z "$fast" ] || [ "$(echo "$t < $fast" | bc -l)" = 1 ]; then fast=$t; fi
        if [ -z "$slow" ] || [ "$(echo "$t > $slow" | bc -l)" = 1 ]; then slow=$t; fi
    done
    nodes=$(sed -n 's/.* = \([0-9]*\) nodes$/\1/p' "$dir/err")
    stages=$(sed -n 's/^  time: \(.*\), total .*/\1/p' "$dir/err")
    final=$(sed -n 's/^  MS + ES + NI .*|  *\([-0-9.]*\)  *\([0-9.]* \.\. [0-9.]*\)  *\([0-9]*\)$/\1, \2 deg, \3 inverted/p' "$dir/err")
    printf '| %s | %s | %.2f .. %.2f s | %s | %s |\n' "${blade#"$meshes"/}" "$nodes" "$fast" "$slow" "$stages" "$final"
done
