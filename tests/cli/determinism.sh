#!/bin/sh
# determinism.sh BINDIR MESHES TMPDIR: the same input gives byte-identical output, run to run and
# for --threads 1 vs 2, for the bundled blades, the BladeGen import and a random blade:
# the stack from the driver four times (1, 2, the default and 3 threads), then its volume mesh in every format
# from turbo-extrude (1 and 2 threads) and from the driver. CGNS files are compared by content
# (cgnsdiff): HDF5 stamps every object with the time it was written, and the CGNS library
# offers no switch to turn that off.
set -eu
bin=$1; meshes=$2; dir=$3
rm -rf "$dir"; mkdir -p "$dir"
fail() { echo "FAIL: $*"; exit 1; }
"$bin/turbo-blade" --random 3 -q -o "$dir/random3.blade"
n=0
for spec in "rotor88:$meshes/rotor88.blade:--layers 6 --add 30" \
            "flared:$meshes/flared.blade:--layers 5 --add 20" \
            "cascade:$meshes/cascade.blade:--layers 3 --add 10 --until-size" \
            "bladegen:$meshes/bladegen-rotor88/BladeGen.inf:--layers 4 --add 10" \
            "random3:$dir/random3.blade:--layers 4 --add 10"; do
    name=${spec%%:*}; rest=${spec#*:}; blade=${rest%%:*}; opts=${rest#*:}
    s=$dir/$name
    # shellcheck disable=SC2086
    "$bin/turbo" mesh "$blade" $opts --threads 1 -q -o "$s-t1.om"
    # shellcheck disable=SC2086
    "$bin/turbo" mesh "$blade" $opts --threads 2 -q -o "$s-t2.om"
    # Again at the default thread count (the cores available: 2 here, so a second run too), and
    # on more threads than cores.
    # shellcheck disable=SC2086
    "$bin/turbo" mesh "$blade" $opts -q -o "$s-t2-again.om"
    # shellcheck disable=SC2086
    "$bin/turbo" mesh "$blade" $opts --threads 3 -q -o "$s-t3.om"
    cmp "$s-t1.om" "$s-t2.om" || fail "$name: turbo mesh --threads 1 and 2 differ"
    cmp "$s-t2.om" "$s-t2-again.om" || fail "$name: two runs of turbo mesh (2 and the default threads) differ"
    cmp "$s-t2.om" "$s-t3.om" || fail "$name: turbo mesh --threads 2 and 3 differ"
    for f in vtu msh su2 cgns; do
        "$bin/turbo-extrude" "$s-t1.om" --threads 1 -q -o "$s-x1.$f"
        "$bin/turbo-extrude" "$s-t1.om" --threads 2 -q -o "$s-x2.$f"
        # shellcheck disable=SC2086
        "$bin/turbo" mesh "$blade" $opts --threads 2 -q -o "$s-driver.$f"
        for other in x2 driver; do
            if [ $f = cgns ]; then
                [ -z "$(cgnsdiff -d "$s-x1.$f" "$s-$other.$f")" ] || fail "$name: CGNS content differs ($other)"
            else
                cmp "$s-x1.$f" "$s-$other.$f" || fail "$name: .$f differs between turbo-extrude --threads 1 and $other"
            fi
        done
        n=$((n + 1))
    done
done
rm -rf "$dir"  # a failure exits first and leaves its files to compare
echo "ok: $n outputs byte-identical across runs, thread counts and driver vs pipe"
