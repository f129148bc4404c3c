#!/usr/bin/env bash
# Regenerates every table in docs/results/, in order, on a clean tree (so
# that each records a revision without "-dirty"), and prints how long each
# generator took. Commit the tables afterwards; scripts/check_results.sh
# then passes. Measured on 2 cores (Xeon @ 2.6 GHz, shared):
#   docs/results/stability.md            scripts/stability.sh              about 3 min
#   docs/results/impacts.md              scripts/seed_figures.sh           about 5 min
#   docs/results/impacts-production.md   scripts/impact_production.sh      about 30 min
#   docs/results/speed-accuracy.md       ejecta study --jobs 2             about 45 min (--quick: 30 s)
# --quick runs `ejecta study --quick` (24 runs) instead of the full study;
# the table then says so in its provenance command.
set -euo pipefail
cd "$(dirname "$0")/.."
study=(--jobs 2)
if [ "${1:-}" = --quick ]; then
  study+=(--quick)
fi
if [ -n "$(git status --porcelain -- . ':(exclude)docs/results')" ]; then
  echo "the tree has uncommitted changes: commit them first, or every table records a -dirty revision" >&2
  exit 1
fi

# timed LABEL COMMAND...: runs COMMAND and prints its wall time.
timed() {
  local label=$1 start
  shift
  start=$(date +%s)
  "$@"
  echo "$label: $(($(date +%s) - start)) s"
}

timed docs/results/stability.md scripts/stability.sh
timed docs/results/impacts.md scripts/seed_figures.sh
timed docs/results/impacts-production.md scripts/impact_production.sh
cargo build --release --locked -q
timed docs/results/speed-accuracy.md target/release/ejecta study "${study[@]}"
scripts/check_results.sh
