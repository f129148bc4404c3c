#!/usr/bin/env bash
# The seed paper's comparison measured across resolution: for both impact
# tests, in axisymmetric (r, z) geometry, with the seed's two schemes (SSPH
# with summed density, equations 1-3 of the seed, and DISPH) at 5, 10 and 20
# cells per projectile radius (CPPR):
#   Al on Al at 5 km/s, to 0.9 s, a frame every 0.05 s;
#   glass on water at 4.64 km/s, to 13.9 us (the seed's last frame), a frame
#   every 0.695 us, in a pool of 20 mm radius and depth instead of the
#   shipped 30 mm: a wave reflected by its side or bottom travels at least
#   30 mm before it is back at the crater, and no wave in water is faster
#   than 2.2 km/s after 2 us, so none arrives before 13.9 us. At 20 CPPR this
#   pool has 160 000 rings instead of 360 000.
# Regenerates docs/results/impacts-resolution.md (the table of every run,
# ejected mass and rim height against time, and whether the seed's "SSPH
# generates greater amounts of ejected mass" holds, and from which
# resolution on), docs/results/impacts-resolution.csv (every frame of every
# run) and the figures in docs/results/impacts-resolution/. About 90 minutes
# on 2 cores. Writes the runs into results/resolution/ (or $1).
# ONLY="al_rz_20cppr glass_rz_10cppr_ssph" runs just those (a name, or a
# name and scheme); the table is built from every run found in the results
# folder; rows of runs made by another revision are marked stale with it.
# measures: scripts/impact_resolution.py
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lib/provenance.sh
. scripts/lib/impacts.sh
provenance="$(provenance_line "${ONLY:+ONLY='$ONLY' }scripts/impact_resolution.sh${1:+ $1}")"
prepare "${1:-results/resolution}"
extra=()
py=$(bash scripts/python-env.sh)

al=(--set "run.end_time=0.9 s" --set "output.every=0.05 s")
glass=(--set "body.water.region.min=(0 mm, -20 mm)" --set "body.water.region.max=(20 mm, 0 mm)"
  --set "output.every=0.695 us")
runs=()
for cppr in 5 10 20; do
  al_spacing=$((500 / cppr))
  glass_spacing=$(awk -v c="$cppr" 'BEGIN { print 1 / c }')
  for scheme in disph ssph; do
    want "al_rz_${cppr}cppr" "$scheme" && run "al_rz_${cppr}cppr" al_on_al_rz "$scheme" "${al[@]}" \
      --set "body.projectile.lattice.spacing=$al_spacing m" --set "body.target.lattice.spacing=$al_spacing m"
    want "glass_rz_${cppr}cppr" "$scheme" && run "glass_rz_${cppr}cppr" glass_on_water_rz "$scheme" "${glass[@]}" \
      --set "body.projectile.lattice.spacing=$glass_spacing mm" --set "body.water.lattice.spacing=$glass_spacing mm"
    runs+=("al_rz_${cppr}cppr $scheme" "glass_rz_${cppr}cppr $scheme")
  done
done

mkdir -p docs/results/impacts-resolution
{
  echo "# The seed's comparison across resolution"
  echo
  echo "$provenance"
  echo
  echo "Generated from \`ejecta analyze\`; do not edit by hand. Both tests in axisymmetric (r, z) geometry, SSPH with"
  echo "summed density (the seed's SSPH) and DISPH, at 5, 10 and 20 cells per projectile radius (CPPR). Glass on water"
  echo "runs in a pool of 20 mm radius and depth (no reflected wave reaches the crater before 13.9 µs; see the script)."
  echo "Ejected mass: target mass above the pre-impact surface moving upward; rim height: the highest target material"
  echo "at or above half its reference density between one and two crater radii from the axis (docs/impacts.md)."
  echo
  table_header
  for r in "${runs[@]}"; do
    # shellcheck disable=SC2086
    if [ -f "$out/${r/ /_}/impact_report.md" ]; then row $r; fi
  done
  echo
  "$py" scripts/impact_resolution.py "$out" docs/results/impacts-resolution.csv docs/results/impacts-resolution
} > docs/results/impacts-resolution.md
echo "wrote docs/results/impacts-resolution.md"
