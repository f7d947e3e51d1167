#!/bin/sh
# regenerate.sh: remakes the malformed blade and BladeGen files of this folder from small valid
# ones (a 3-section rotor88, the bundled BladeGen export thinned out): each file has one thing
# wrong. Run from this folder; tests/cli/bad_input.sh holds each file's expected message. The
# .om cases are made by bad_input.sh itself from a stack the tools write (binary, checksummed).
set -eu
B=../fuzz/corpus/blade/rotor88_small.blade
sed '1s/.*/libturbo-blade 9/' "$B" >blade_version.blade
sed '1s/.*/notablade 1/' "$B" >blade_magic.blade
sed 's/^units m/units furlong/' "$B" >blade_units.blade
grep -v '^units' "$B" >blade_nounits.blade
sed '7s/^[^ ]*/nan/' "$B" >blade_nan.blade
sed '7s/^[^ ]*/inf/' "$B" >blade_inf.blade
sed 's/^annular 50/annular 0/' "$B" >blade_count0.blade
sed 's/^annular 50/annular 2.5/' "$B" >blade_countfrac.blade
sed '12s/37/99999999999/' "$B" >blade_hugecount.blade
sed '12s/37/-5/' "$B" >blade_negcount.blade
sed '12s/37/2/' "$B" >blade_toofew.blade
sed '7s/.*/-0.3 3/;8s/.*/0.3 3/' "$B" >blade_hub_above.blade
awk 'NR==14{print "1 2"; next} {print}' "$B" >blade_short.blade
awk 'NR==14{print "1 2 3 4"; next} {print}' "$B" >blade_long.blade
awk 'NR==20{a=$0; next} NR==40{print; print a; next} {print}' "$B" >blade_selfcross.blade
awk 'NR>=51 && NR<=69 {$1 = $1 / 1.5; $2 = $2 / 1.5} {print}' "$B" >blade_crossing.blade
awk 'NR>=88 {next} {print}' "$B" >blade_nospan.blade
# BladeGen: the four files in one folder each; the profile thinned to 3 sections.
E=../../meshes/bladegen-rotor88
inf() {
    rm -rf "$1"; mkdir -p "$1"
    cp "$E/BladeGen.inf" "$E/hub.curve" "$E/shroud.curve" "$1/"
    awk '/^#.*Profile/ {k++; keep = (k == 1 || k == 6 || k == 11); c = 0; if (keep) print; next}
         keep && NF { if (c % 6 == 0) print; c++ }' "$E/profile.curve" >"$1/profile.curve"
}
inf inf_missing; rm inf_missing/hub.curve
inf inf_units; sed -i 's/Geometry Units: MM/Geometry Units: LEAGUES/' inf_units/BladeGen.inf
inf inf_axis; sed -i 's/Axis of Rotation: X/Axis of Rotation: Q/' inf_axis/BladeGen.inf
inf inf_empty; : >inf_empty/profile.curve
inf inf_garbage; head -c 2000 blade_garbage.blade >inf_garbage/shroud.curve
inf inf_nan; awk 'done != 1 && /^ *-?[0-9]/ {sub(/^ *-?[0-9][0-9.eE+-]*/, "nan"); done = 1} {print}' inf_nan/profile.curve >inf_nan/p && mv inf_nan/p inf_nan/profile.curve
inf inf_splitter; sed -i 's/Number of Blades Per Set: 1/Number of Blades Per Set: 2/' inf_splitter/BladeGen.inf
inf inf_nokey; grep -v 'Geometry Units' inf_nokey/BladeGen.inf >inf_nokey/x && mv inf_nokey/x inf_nokey/BladeGen.inf
