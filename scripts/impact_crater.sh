#!/usr/bin/env bash
# Crater growth of glass on water in (r, z) to 200 us, the end of the
# transient crater's growth (workflows/impacts/glass_on_water_crater_rz.ej:
# 5 CPPR next to the impact, in a graded 96 mm pool with absorbing side and
# floor), with DISPH, SSPH and SSPH with continuity density; regenerates
# docs/results/impacts-crater.md: each run's diagnostics (as in
# docs/results/impacts-production.md) and its crater depth, radius and rim
# height against time. About 80 minutes on 2 cores. Writes into
# results/crater/ (or $1). ONLY="glass_rz_crater_ssph" runs just that one.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lib/provenance.sh
. scripts/lib/impacts.sh
provenance="$(provenance_line "${ONLY:+ONLY='$ONLY' }scripts/impact_crater.sh${1:+ $1}")"
prepare "${1:-results/crater}"
extra=()

schemes=(disph ssph ssph_continuity)
for scheme in "${schemes[@]}"; do
  want glass_rz_crater "$scheme" && run glass_rz_crater glass_on_water_crater_rz "$scheme"
done

# growth QUANTITY COLUMN: one line per snapshot time, the quantity in mm for
# each scheme, read from the runs' impact_frames.csv.
growth() {
  local -a files=()
  for scheme in "${schemes[@]}"; do files+=("$out/glass_rz_crater_$scheme/impact_frames.csv"); done
  awk -F, -v col="$2" '
    FNR == 1 { run++; for (i = 1; i <= NF; i++) if ($i == col) c = i; next }
    { t = sprintf("%.4g", $1 * 1e6); if (!(t in seen)) { seen[t] = 1; times[++n] = t }
      v[t, run] = sprintf("%.2f", $c * 1e3) }
    END { for (k = 1; k <= n; k++) { t = times[k]; line = "| " t " µs"
            for (r = 1; r <= run; r++) line = line " | " ((t, r) in v ? v[t, r] : "")
            print line " |" } }' "${files[@]}"
}

{
  echo "# Crater growth: glass on water to 200 µs"
  echo
  echo "$provenance"
  echo
  echo "Generated from \`ejecta analyze\`; do not edit by hand. Pierazzo et al. (2008) validation 1: a 2 mm glass sphere"
  echo "(\`wet_tuff\` Tillotson, as in the seed paper) at 4.64 km/s onto water, strengthless, with gravity, in (r, z) at"
  echo "5 cells per projectile radius, in a graded pool of 96 mm whose outer 16 mm absorb the outgoing waves"
  echo "(\`workflows/impacts/glass_on_water_crater_rz.ej\`). \`ssph_continuity\` is standard SPH with the density from"
  echo "the continuity equation. The energy error counts the energy the absorbing layers took. Definitions: docs/impacts.md."
  echo
  table_header
  for scheme in "${schemes[@]}"; do
    if [ -f "$out/glass_rz_crater_$scheme/impact_report.md" ]; then row glass_rz_crater "$scheme"; fi
  done
  for q in "crater depth:crater_depth_m" "crater radius:crater_radius_m" "rim height:rim_height_m"; do
    echo
    echo "${q%%:*} (mm) against time:"
    echo
    printf '| t |'; printf ' %s |' "${schemes[@]}"; echo
    echo "|---|---|---|---|"
    growth "${q%%:*}" "${q##*:}"
  done
} > docs/results/impacts-crater.md
echo "wrote docs/results/impacts-crater.md"
