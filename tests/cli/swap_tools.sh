#!/bin/sh
# swap_tools.sh BINDIR MESHES TMPDIR: turbo-swap, turbo-advance and the driver turbo mesh as a
# user runs them (6 layers, control layers 40 % of span apart, to keep the test short).
set -eu
bin=$1; meshes=$2; dir=$3
rm -rf "$dir"; mkdir -p "$dir"
fail() { echo "FAIL: $*"; exit 1; }
blade=$meshes/rotor88.blade
# The driver and the pipe of single tools doing the same steps give the same bytes.
"$bin/turbo" mesh "$blade" --layers 6 --advance 0.4 --add 0 --threads 1 -q -o "$dir/driver.om"
"$bin/turbo-source" "$blade" --layers 6 | "$bin/turbo-advance" --advance 0.4 | "$bin/turbo-swap" --with-smoothing >"$dir/pipe.om"
cmp "$dir/driver.om" "$dir/pipe.om" || fail "turbo mesh and the pipe differ"
"$bin/turbo" mesh "$blade" --layers 6 --advance 0 --add 0 -q -o "$dir/driver0.om"
"$bin/turbo-source" "$blade" --layers 6 | "$bin/turbo-map" --method patched -q 2>/dev/null | "$bin/turbo-smooth" --warm-start |
    "$bin/turbo-swap" --with-smoothing >"$dir/pipe0.om"
cmp "$dir/driver0.om" "$dir/pipe0.om" || fail "turbo mesh --advance 0 and map | smooth --warm-start | swap differ"
# Without the warm start: every layer smoothed from its mapping, turbo-smooth's default.
"$bin/turbo" mesh "$blade" --layers 6 --advance 0 --add 0 --no-warm-start -q -o "$dir/cold0.om"
"$bin/turbo-source" "$blade" --layers 6 | "$bin/turbo-map" --method patched -q 2>/dev/null | "$bin/turbo-smooth" |
    "$bin/turbo-swap" --with-smoothing >"$dir/cold_pipe0.om"
cmp "$dir/cold0.om" "$dir/cold_pipe0.om" || fail "turbo mesh --advance 0 --no-warm-start and map | smooth | swap differ"
cmp -s "$dir/driver0.om" "$dir/cold0.om" && fail "--no-warm-start changed nothing"
# The preconditioner changes the relaxation.
"$bin/turbo" mesh "$blade" --layers 6 --advance 0 --add 0 --relax-plain -q -o "$dir/plain0.om"
cmp -s "$dir/driver0.om" "$dir/plain0.om" && fail "--relax-plain changed nothing"
cmp -s "$dir/driver.om" "$dir/driver0.om" && fail "--advance changed nothing"
# With node insertion: the driver and the pipe ending in turbo-refine agree too (the driver
# relaxes once, in node insertion's settling: turbo-swap then must not).
"$bin/turbo" mesh "$blade" --layers 4 --add 8 --step-fraction 0.5 -q -o "$dir/driver_ni.om"
"$bin/turbo-source" "$blade" --layers 4 | "$bin/turbo-advance" | "$bin/turbo-swap" --with-smoothing --no-relax |
    "$bin/turbo-refine" --add 8 --step-fraction 0.5 >"$dir/pipe_ni.om"
cmp "$dir/driver_ni.om" "$dir/pipe_ni.om" || fail "turbo mesh --add and the pipe through turbo-refine differ"
"$bin/turbo-quality" --json "$dir/pipe_ni.om" | grep -q '"inverted": [1-9]' && fail "inverted triangles after refine"
# --until-size through the driver and through turbo-refine: the same bytes, tubes split.
"$bin/turbo" mesh "$blade" --layers 4 --add 0 --until-size --size-tolerance 1 --step-fraction 0.5 -q -o "$dir/driver_size.om"
"$bin/turbo-source" "$blade" --layers 4 | "$bin/turbo-advance" | "$bin/turbo-swap" --with-smoothing --no-relax |
    "$bin/turbo-refine" --until-size --size-tolerance 1 --step-fraction 0.5 -v -o "$dir/pipe_size.om" 2>"$dir/err"
cmp "$dir/driver_size.om" "$dir/pipe_size.om" || fail "turbo mesh --until-size and turbo-refine --until-size differ"
grep -q "turbo-refine: [1-9][0-9]* vertices inserted" "$dir/err" || fail "--until-size inserted nothing: $(cat "$dir/err")"
# The relaxation: on by default, --no-relax turns it off, and it raises the min tau here.
"$bin/turbo" mesh "$blade" --layers 6 --advance 0 --add 0 --no-relax -q -o "$dir/norelax.om"
cmp -s "$dir/driver0.om" "$dir/norelax.om" && fail "--no-relax changed nothing"
tau_of() { "$bin/turbo-quality" --json "$1" | grep '"overall"' | sed -n 's/.*"min_tau": \([-0-9.e]*\),.*/\1/p'; }
awk -v a="$(tau_of "$dir/driver0.om")" -v b="$(tau_of "$dir/norelax.om")" 'BEGIN { exit !(a > b) }' ||
    fail "the relaxation did not raise the min tau: $(tau_of "$dir/driver0.om") against $(tau_of "$dir/norelax.om")"
# Thread count and reruns do not change the bytes.
"$bin/turbo" mesh "$blade" --layers 6 --advance 0.4 --add 0 --threads 2 -q -o "$dir/threads.om"
cmp "$dir/driver.om" "$dir/threads.om" || fail "thread count changes turbo mesh's output"
# The result: every layer set, no inverted triangle, exact pairs.
"$bin/turbo-quality" --json "$dir/driver.om" >"$dir/q.json"
grep -q '"set_layers": 6' "$dir/q.json" || fail "not every layer set"
grep -q '"inverted": [1-9]' "$dir/q.json" && fail "inverted triangles in the result"
# The summary and the progress lines.
"$bin/turbo" mesh "$blade" --layers 6 --advance 0 --add 10 -o "$dir/v.om" 2>"$dir/err"
for stage in source advance swap refine write; do grep -q "turbo mesh: $stage" "$dir/err" || fail "no $stage line"; done
grep -q "0 inverted triangles" "$dir/err" || fail "no summary"
for row in "mapping only" "MS (all" "MS + ES  " "MS + ES + NI"; do grep -q "  $row" "$dir/err" || fail "no '$row' row"; done
cmp -s "$dir/v.om" "$dir/driver0.om" && fail "--add 10 changed nothing"
# turbo-swap alone: swaps something on a smoothed stack, then nothing more.
"$bin/turbo-source" "$blade" --layers 6 | "$bin/turbo-map" -q 2>/dev/null | "$bin/turbo-smooth" >"$dir/smoothed.om"
"$bin/turbo-swap" "$dir/smoothed.om" -v -o "$dir/swapped.om" 2>"$dir/err"
grep -q "pass 1: [1-9]" "$dir/err" || fail "nothing swapped: $(cat "$dir/err")"
"$bin/turbo-swap" "$dir/swapped.om" -v -o "$dir/again.om" 2>"$dir/err"
grep -q "^turbo-swap: 0 swaps" "$dir/err" || fail "a second swap pass swapped: $(cat "$dir/err")"
cmp "$dir/swapped.om" "$dir/again.om" || fail "swapping a swapped stack changed it"
echo ok
