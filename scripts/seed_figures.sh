#!/usr/bin/env bash
# The seed paper's two impact tests with both schemes, at CI size (5 cells
# per projectile radius): Al on Al at 5 km/s (Fig. 1, t = 0.11 s; and to
# 0.9 s for the peak-pressure decay to d/a = 10) in planar 2D, axisymmetric
# (r, z) and a 3D quarter domain, and glass on water at 4.64 km/s (Fig. 2,
# t = 13.9 us) in planar 2D and axisymmetric geometry. Writes into
# results/seed/ (or $1):
#   fig1_al_on_al.png, fig2_glass_on_water.png   planar 2D, DISPH left, SSPH right, by body / material
#   fig1_al_on_al_rz.png, fig2_glass_on_water_rz.png   the same in (r, z)
#   <run>_<scheme>/                              snapshots and `ejecta analyze` output
# and regenerates the SSPH/DISPH table docs/results/impacts.md from the
# analysis reports. SEED_SETS adds overrides to every run (see the workflow
# headers); scripts/impact_production.sh runs the production sizes.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lib/provenance.sh
. scripts/lib/impacts.sh
provenance="$(provenance_line "${SEED_SETS:+SEED_SETS='$SEED_SETS' }scripts/seed_figures.sh${1:+ $1}")"
prepare "${1:-results/seed}"
read -r -a extra <<< "${SEED_SETS:-}"

decay=(--set "run.end_time=0.9 s" --set "output.every=0.15 s")
runs=(al_on_al_2d al_on_al_2d_decay al_on_al_rz al_on_al_rz_decay al_on_al_3d glass_on_water_2d glass_on_water_rz)
for scheme in disph ssph; do
  run al_on_al_2d al_on_al_2d "$scheme"
  run al_on_al_2d_decay al_on_al_2d "$scheme" "${decay[@]}"
  run al_on_al_rz al_on_al_rz "$scheme"
  run al_on_al_rz_decay al_on_al_rz "$scheme" "${decay[@]}"
  run al_on_al_3d al_on_al_3d "$scheme"
  run glass_on_water_2d glass_on_water_2d "$scheme"
  run glass_on_water_rz glass_on_water_rz "$scheme"
done

for geometry in 2d rz; do
  suffix=${geometry/2d/}
  "$bin" render "$(last "$out/al_on_al_${geometry}_disph")" "$(last "$out/al_on_al_${geometry}_ssph")" --color body --out "$out/fig1_al_on_al${suffix:+_$suffix}.png"
  "$bin" render "$(last "$out/glass_on_water_${geometry}_disph")" "$(last "$out/glass_on_water_${geometry}_ssph")" --color material --out "$out/fig2_glass_on_water${suffix:+_$suffix}.png"
done

{
  echo "# Impact tests: SSPH against DISPH"
  echo
  echo "$provenance"
  echo
  echo "Generated from \`ejecta analyze\`; do not edit by hand. CI size (5 cells per projectile radius) unless SEED_SETS says otherwise${SEED_SETS:+: \`$SEED_SETS\`}."
  echo "Planar 2D (\`_2d\`) models cylinders: its P_cc and n are not directly comparable with Pierazzo et al. (2008)"
  echo "(5 km/s envelope: P_cc 40.4 ± 6.2 GPa, n 1.2 ± 0.1, axisymmetric and 3D codes); the axisymmetric"
  echo "(\`_rz\`) runs are. The 3D run is a quarter domain with two mirror planes, 3 km deep (d/a = 6: no n)."
  echo "The contact gap is the mean distance from the projectile's interface particles to the nearest"
  echo "target particle, in lattice spacings (1 on an undisturbed contact; see docs/impacts.md)."
  echo "Production sizes (20 CPPR): docs/results/impacts-production.md."
  echo
  table_header
  for name in "${runs[@]}"; do
    for scheme in ssph disph; do
      row "$name" "$scheme"
    done
  done
  echo
  echo "Figures: \`$out/fig1_al_on_al.png\`, \`fig1_al_on_al_rz.png\` (Al on Al, t = 0.11 s) and"
  echo "\`fig2_glass_on_water.png\`, \`fig2_glass_on_water_rz.png\` (glass on water, t = 13.9 µs),"
  echo "DISPH left, SSPH right, coloured by body (Fig. 1) and by material (Fig. 2)."
} > docs/results/impacts.md
echo "wrote the figures in $out and docs/results/impacts.md"
