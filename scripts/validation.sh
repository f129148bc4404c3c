#!/usr/bin/env bash
# The Prater (1970) validation (docs/verification.md): the transient crater
# of a 6.35 mm aluminium sphere at 7 km/s in 6061-T6 (von Mises,
# Johnson-Cook) and 1100-O (Johnson-Cook), axisymmetric, to 80 us, with DISPH
# and SSPH, each held against the measured radius and depth
# (`ejecta analyze`, then scripts/crater_experiment.py); regenerates
# docs/results/validation.md.
# CPPR="10" (the default), "20" or "10 20" sets the resolutions;
# ONLY="disph" or ONLY="prater_6061_rz_ssph" (scene_scheme) runs just those;
# END_ssph="15 us" (END_disph likewise) ends that scheme's runs early.
# Writes into results/validation/cppr*/ (or under $1). At 10 CPPR a run takes
# 10 to 40 minutes on 2 cores, at 20 CPPR about 8 times that.
# measures: scripts/crater_experiment.py workflows/validation/prater1970_6061-T6.csv workflows/validation/prater1970_1100-O.csv
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lib/provenance.sh
cpprs=${CPPR:-10}
for cppr in $cpprs; do
  case "$cppr" in
    10 | 20) ;;
    *) echo "CPPR takes 10 and 20, not $cppr" >&2; exit 2 ;;
  esac
done
provenance="$(provenance_line "${CPPR:+CPPR='$CPPR' }${ONLY:+ONLY='$ONLY' }${END_disph:+END_disph='$END_disph' }${END_ssph:+END_ssph='$END_ssph' }scripts/validation.sh${1:+ $1}")"
revision=$(provenance_revision)
results=${1:-results/validation}
mkdir -p "$results" docs/results
cargo build --release --locked -q
bin=target/release/ejecta
python=$(scripts/python-env.sh)

scenes=(
  "prater_6061_rz:6061-T6:von Mises Y 414 MPa:workflows/validation/prater_6061_rz.ej:workflows/validation/prater1970_6061-T6.csv"
  "prater_6061_jc_rz:6061-T6:Johnson-Cook:workflows/validation/prater_6061_jc_rz.ej:workflows/validation/prater1970_6061-T6.csv"
  "prater_1100_rz:1100-O:Johnson-Cook:workflows/validation/prater_1100_rz.ej:workflows/validation/prater1970_1100-O.csv"
)
schemes=(disph ssph)

wanted() { [ -z "${ONLY:-}" ] || [[ " $ONLY " == *" $1 "* ]] || [[ " $ONLY " == *" $2 "* ]] || [[ " $ONLY " == *" $1_$2 "* ]]; }

# simulate NAME WORKFLOW EXPERIMENT SCHEME CPPR: the run and its analysis
# in $results/cpprCPPR/NAME_SCHEME/; a numerical failure is a result and is
# recorded.
simulate() {
  local dir="$results/cppr$5/$1_$4" start end spacing early="END_$4"
  local -a until=()
  [ -z "${!early:-}" ] || until=(--set "run.end_time=${!early}")
  spacing="$(awk -v k="$5" 'BEGIN { printf "%.6g mm", 3.175 / k }')"
  mkdir -p "$results/cppr$5"
  start=$(date +%s.%N)
  rm -f "$dir/failed" "$dir/revision"
  if ! "$bin" run -q "$2" --output "$dir" --checkpoint-dir "$dir/checkpoints" --force \
    --set "simulation.scheme=$4" --set "body.projectile.lattice.spacing=$spacing" \
    --set "body.target.lattice.spacing=$spacing" ${until[@]+"${until[@]}"} > "$dir.log" 2>&1; then
    grep -m1 '^error:' "$dir.log" | sed 's/^error: //' > "$dir/failed" || true
    [ -s "$dir/failed" ] || { cat "$dir.log"; return 1; }
  fi
  end=$(date +%s.%N)
  awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f\n", b - a }' > "$dir/wall_seconds"
  echo "$revision" > "$dir/revision"
  "$bin" analyze "$dir" > /dev/null
  "$python" scripts/crater_experiment.py "$dir" "$3" > /dev/null
  echo "$1 $4: $(cat "$dir/wall_seconds") s"
}

for cppr in $cpprs; do
  for s in "${scenes[@]}"; do
    IFS=: read -r name _ _ workflow experiment <<< "$s"
    for scheme in "${schemes[@]}"; do
      if wanted "$name" "$scheme"; then simulate "$name" "$workflow" "$experiment" "$scheme" "$cppr"; fi
    done
  done
done

# difference DIR QUANTITY PHASE: the run's relative difference from the
# measured mean of that phase ("" where no point falls within the run).
difference() {
  awk -F'|' -v q=" $2 " -v p=" $3 " '$2 == q && $3 == p { gsub(/ /, "", $7); print $7 }' "$1/impact_experiment.md"
}

# plateau EXPERIMENT QUANTITY: the measured mean over the plateau points, in cm.
plateau() {
  awk -F, -v q="$2" '$1 == q && $4 == "plateau" { s += $3; n++ } END { printf "%.3f", s / n }' "$1"
}

# row NAME TARGET STRENGTH SCHEME CPPR: one line of the table, from the
# run's log and report; a run made by another revision is marked stale.
row() {
  local d="$results/cppr$5/$1_$4" made label=$1 summary steps particles rate injected t_end
  made=$(cat "$d/revision" 2>/dev/null || echo unknown)
  [ "$made" = "$revision" ] || label="$1 (stale: revision $made)"
  if [ -f "$d/failed" ]; then
    echo "| $label | $2 | $3 | $4 | $5 | stopped: $(cat "$d/failed") ||||||||| $(cat "$d/wall_seconds") s |"
    return
  fi
  summary=$(grep -E '^[a-z0-9_]+: [0-9]+ particles, [0-9]+ steps' "$d.log" | tail -1)
  particles=$(sed -n 's/.*: \([0-9]*\) particles.*/\1/p' <<< "$summary")
  steps=$(sed -n 's/.* \([0-9]*\) steps.*/\1/p' <<< "$summary")
  rate=$(sed -n 's/.*s, \([0-9.e+]*\) particle-steps\/s.*/\1/p' <<< "$summary")
  t_end=$(awk -F, 'END { printf "%.4g", $1 * 1e6 }' "$d/impact_frames.csv")
  injected=$(awk -F'|' 'index($0, "| energy injected by floors") == 1 { print $3 }' "$d/impact_report.md" |
    sed 's/.*(\([^ ]*\) of the initial.*/\1/')
  echo "| $1 | $2 | $3 | $4 | $5 | $particles | $steps | $t_end µs | $(difference "$d" radius growth) | $(difference "$d" depth growth) |" \
    "$(difference "$d" radius plateau) | $(difference "$d" depth plateau) | $(awk -F, 'END { printf "%.3f", $7 * 100 }' "$d/impact_frames.csv") cm |" \
    "$(awk -F, 'END { printf "%.3f", $6 * 100 }' "$d/impact_frames.csv") cm | $injected | $rate | $(cat "$d/wall_seconds") s |" |
    sed "s/^| $1 |/| $label |/"
}

table=docs/results/validation.md
{
  echo "# Validation: the Prater (1970) crater"
  echo
  echo "$provenance"
  echo
  echo "Generated by scripts/validation.sh from \`ejecta analyze\` and scripts/crater_experiment.py; do not edit by hand. A 6.35 mm aluminium"
  echo "sphere at 7 km/s, vertical, into aluminium targets (Pierazzo et al. 2008, validation 2), axisymmetric (r, z), to"
  echo "80 µs (the scenes of workflows/validation/, docs/verification.md), at CPPR cells per projectile radius (spacing"
  echo "3.175 mm / CPPR in projectile and target). Each difference is (run − measured)/measured of the means over the"
  echo "measured points of that phase, the run interpolated at their times: growth 3–15 µs; plateau from the time the"
  echo "source gives (6061-T6: R from 25 µs, D from 14 µs; 1100-O: R from 26 µs, D from 31 µs). The measured plateau"
  echo "means: 6061-T6 R $(plateau workflows/validation/prater1970_6061-T6.csv radius) cm, D $(plateau workflows/validation/prater1970_6061-T6.csv depth) cm;" \
    "1100-O R $(plateau workflows/validation/prater1970_1100-O.csv radius) cm, D $(plateau workflows/validation/prater1970_1100-O.csv depth) cm."
  echo "Energy injected: what the floors on negative internal energies added, over the initial kinetic energy."
  echo
  echo "| scene | target | strength | scheme | CPPR | particles | steps | t_end | R growth | D growth | R plateau | D plateau | R at t_end | D at t_end | energy injected / KE0 | particle-steps/s | wall |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
  for cppr in $cpprs; do
    for s in "${scenes[@]}"; do
      IFS=: read -r name target strength _ _ <<< "$s"
      for scheme in "${schemes[@]}"; do
        if [ -f "$results/cppr$cppr/${name}_$scheme/impact_report.md" ]; then
          row "$name" "$target" "$strength" "$scheme" "$cppr"
        fi
      done
    done
  done
  echo
  echo "Each run's reports: \`$results/cpprCPPR/SCENE_SCHEME/impact_report.md\` and \`impact_experiment.md\`, with R(t) and"
  echo "D(t) against the measured points in \`impact_crater_experiment.png\`."
} > "$table"
echo "wrote $table"
