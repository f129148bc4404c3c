#!/usr/bin/env bash
# Runs the stability suite (tests/stability.rs) and writes its table,
# docs/results/stability.md (or $1): per case and scheme the outcome, the
# energy error, the energies raised to 0, the case's density error, the shortest time step and the
# wall time of the run (a test's runs share the machine with the others).
# measures: tests/stability.rs tests/common tests/data/workflows
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lib/provenance.sh
provenance="$(provenance_line "scripts/stability.sh${1:+ $1}")"
out="${1:-docs/results/stability.md}"
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
cargo nextest run --locked --cargo-profile ci --test stability --no-capture --test-threads 1 2>&1 | tee "$log" >/dev/null
rows="$(grep '^stability-row' "$log" | sed 's/^stability-row //')"
if [ -z "$rows" ]; then
  echo "no stability rows: did the suite run?" >&2
  exit 1
fi
{
  echo "# Stability at the extremes"
  echo
  echo "$provenance"
  echo
  echo "Generated from \`tests/stability.rs\`; do not edit by hand. Every case runs with both"
  echo "schemes and either completes with the checks of its test (momentum, energy, the"
  echo "negative energies raised to 0, and the known answer where there is one) or stops"
  echo "with a clear error. Energies raised to 0 and smoothing lengths held at \`h_max\`"
  echo "are counted in the log and in \`--stats\`. Energy error: (E1 − E0)/|E0|. The"
  echo "density error is defined per case."
  echo
  echo "| case | scheme | outcome | energy error | energies raised to 0 | density error | shortest step (s) | wall (s) |"
  echo "|---|---|---|---|---|---|---|---|"
  echo "$rows"
} > "$out"
echo "wrote $out"
