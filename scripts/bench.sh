#!/usr/bin/env bash
# Performance benchmark on the reference problem workflows/bench/shocktube_3d.ej
# (24 576 particles) and its 8x larger variant: particle-steps/s, neighbours,
# effective interactions/s (particle-steps/s x mean neighbours x 2, for the
# density and the force pass), seconds per step by part, peak memory per
# particle, the 1 -> 2 thread speedup and the growth of the step time with N.
# Not a test: it measures. Usage: scripts/bench.sh [--quick]  (--quick skips the 8x run)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked -q
bin=target/release/ejecta
wf=workflows/bench/shocktube_3d.ej
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

run() { # name threads [--set ...]
  local name=$1 threads=$2
  shift 2
  "$bin" run "$wf" -q --output "$out/$name" --checkpoint-dir "$out/$name.checkpoints" --threads "$threads" --stats "$@" > "$out/$name.stats"
}
get() { awk -v k="$2" '$1 == k { print $2 }' "$out/$1.stats"; }

echo "== $(nproc) cores; $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
run base1 1
run base2 2
if [ "${1:-}" != "--quick" ]; then
  run large2 2 --set "body.left.lattice.spacing=1/256" --set "body.right.lattice.spacing=(1/128, 1/256, 1/256)"
fi

report() {
  local r=$1
  printf '%-8s N=%-7s steps=%-4s %9.0f particle-steps/s  %5.1f neighbours  %.3e eff. interactions/s  %6.0f B/particle\n' \
    "$r" "$(get "$r" particles)" "$(get "$r" steps)" "$(get "$r" particle_steps_per_second)" \
    "$(get "$r" mean_neighbours)" "$(get "$r" effective_interactions_per_second)" "$(get "$r" peak_memory_bytes_per_particle)"
  printf '         s/step: tree %s  neighbours %s  density %s  force %s  integration %s  io %s\n' \
    "$(get "$r" seconds_per_step_tree)" "$(get "$r" seconds_per_step_neighbours)" "$(get "$r" seconds_per_step_density)" \
    "$(get "$r" seconds_per_step_force)" "$(get "$r" seconds_per_step_integration)" "$(get "$r" seconds_per_step_io)"
}
report base1
report base2
awk -v a="$(get base1 wall_seconds)" -v b="$(get base2 wall_seconds)" 'BEGIN { printf "speedup 1 -> 2 threads: %.2fx\n", a / b }'
if [ -f "$out/large2.stats" ]; then
  report large2
  awk -v n1="$(get base2 particles)" -v n2="$(get large2 particles)" \
      -v r1="$(get base2 particle_steps_per_second)" -v r2="$(get large2 particle_steps_per_second)" 'BEGIN {
        # Time per step per particle; N log N growth allows a factor log(n2)/log(n1).
        g = r1 / r2; nlogn = log(n2) / log(n1);
        printf "time per step grows as N^%.3f; per particle x%.2f (N log N allows x%.2f)\n", log((n2 / r2) / (n1 / r1)) / log(n2 / n1), g, nlogn }'
fi
