#!/usr/bin/env bash
# Distributed-run benchmark: the 3D benchmark workflow
# (workflows/bench/shocktube_3d.ej, 24 576 particles) and its 8x larger
# variant (196 608 particles, first 20 steps) on 1 rank x 2 threads (no
# MPI), 2 ranks x 1 thread and 2 ranks x 2 threads (MPICH). For each: the
# time per step and its split (compute: tree, neighbours, density, force,
# integration; exchange, of which layout; decomposition; I/O), the bytes
# exchanged per step (all ranks), the peak memory of the largest rank, and
# a check that the last snapshot is the same, bit for bit, as the
# one-process run's. Timings are the first rank's. Not a test: it measures.
# Usage: scripts/bench_mpi.sh [--quick]   (--quick skips the 8x variant)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked -q --features mpio
bin=target/release/ejecta
wf=workflows/bench/shocktube_3d.ej
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

run() { # name ranks threads [--set ...]
  local name=$1 ranks=$2 threads=$3
  shift 3
  local launch=()
  if [ "$ranks" -gt 1 ]; then launch=(mpirun -n "$ranks"); fi
  "${launch[@]}" "$bin" run "$wf" -q --output "$out/$name" --checkpoint-dir "$out/$name.checkpoints" \
    --threads "$threads" --stats "$@" > "$out/$name.stats"
}
get() { awk -v k="$2" '$1 == k { print $2 }' "$out/$1.stats"; }

report() { # name label reference
  local r=$1 label=$2 ref=$3
  awk -v label="$label" \
      -v steps="$(get "$r" steps)" -v wall="$(get "$r" wall_seconds)" \
      -v tree="$(get "$r" seconds_per_step_tree)" -v nb="$(get "$r" seconds_per_step_neighbours)" \
      -v dens="$(get "$r" seconds_per_step_density)" -v force="$(get "$r" seconds_per_step_force)" \
      -v integ="$(get "$r" seconds_per_step_integration)" -v io="$(get "$r" seconds_per_step_io)" \
      -v ex="$(get "$r" seconds_per_step_exchange)" -v lay="$(get "$r" seconds_per_step_layout)" \
      -v dec="$(get "$r" seconds_per_step_decomposition)" -v bytes="$(get "$r" bytes_exchanged_per_step)" \
      -v rate="$(get "$r" particle_steps_per_second)" -v mem="$(get "$r" peak_memory_bytes)" 'BEGIN {
        compute = tree + nb + dens + force + integ
        printf "%-22s %8.4f s/step  %9.0f particle-steps/s  compute %.4f  exchange %.4f (layout %.4f)  decomposition %.4f  io %.4f  %10.0f B/step  peak %.0f MB/rank\n",
          label, wall / steps, rate, compute, ex, lay, dec, io, bytes, mem / 1e6 }'
  local last
  last=$(ls "$out/$ref" | grep '\.h5$' | sort | tail -1)
  if h5diff -q "$out/$ref/$last" "$out/$r/$last" > /dev/null 2>&1; then
    echo "                       $last: bitwise the one-process run's"
  else
    echo "                       $last: DIFFERS from the one-process run's" >&2
    exit 1
  fi
}

echo "== $(nproc) cores; $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); MPICH $(mpirun --version | awk "/Version:/ { print \$2; exit }")"
echo "== 3D benchmark, 24 576 particles"
run base_1x2 1 2
run base_2x1 2 1
run base_2x2 2 2
report base_1x2 "1 rank x 2 threads" base_1x2
report base_2x1 "2 ranks x 1 thread" base_1x2
report base_2x2 "2 ranks x 2 threads" base_1x2

if [ "${1:-}" != "--quick" ]; then
  large=(--set "body.left.lattice.spacing=1/256" --set "body.right.lattice.spacing=(1/128, 1/256, 1/256)"
    --set "run.max_steps=20")
  echo "== 8x variant, 196 608 particles, 20 steps"
  run large_1x2 1 2 "${large[@]}"
  run large_2x1 2 1 "${large[@]}"
  run large_2x2 2 2 "${large[@]}"
  report large_1x2 "1 rank x 2 threads" large_1x2
  report large_2x1 "2 ranks x 1 thread" large_1x2
  report large_2x2 "2 ranks x 2 threads" large_1x2
fi
