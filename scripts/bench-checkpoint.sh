#!/usr/bin/env bash
# Checkpoint cost on the 3D benchmark workflow (workflows/bench/shocktube_3d.ej,
# 24 576 particles) and its 8x variant: write time (write, fsync, rename and
# the verifying read-back), read-and-verify time, and bytes per particle.
# Not a test: it measures. Usage: scripts/bench-checkpoint.sh [--quick]
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked -q
bin=target/release/ejecta
wf=workflows/bench/shocktube_3d.ej
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

measure() { # name [--set ...]
  local name=$1
  shift
  "$bin" run "$wf" -q --output "$out/$name" --checkpoint-dir "$out/$name.ckpt" --stats \
    --set checkpoint.every_steps=5 --set run.max_steps=20 "$@" > "$out/$name.stats"
  local n write file size t0 t1
  n=$(awk '$1 == "particles" { print $2 }' "$out/$name.stats")
  write=$(awk '$1 == "seconds_per_checkpoint" { print $2 }' "$out/$name.stats")
  file=$(ls "$out/$name.ckpt"/checkpoint_*.h5 | tail -1)
  size=$(stat -c %s "$file")
  # Read and verify every checksum, three times; the fastest counts.
  best=1e9
  for _ in 1 2 3; do
    t0=$(date +%s.%N); "$bin" inspect "$file" > /dev/null; t1=$(date +%s.%N)
    best=$(awk -v a="$best" -v b="$(awk -v x="$t0" -v y="$t1" 'BEGIN { print y - x }')" 'BEGIN { print (b < a) ? b : a }')
  done
  awk -v name="$name" -v n="$n" -v w="$write" -v s="$size" -v r="$best" 'BEGIN {
    printf "%-6s N=%-7d checkpoint %8.0f B (%5.1f B/particle)  write+verify %.4f s (%.2f us/particle)  read+verify %.4f s (%.2f us/particle)\n",
      name, n, s, s / n, w, 1e6 * w / n, r, 1e6 * r / n }'
}

echo "== $(nproc) cores; $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
measure base
if [ "${1:-}" != "--quick" ]; then
  measure large --set "body.left.lattice.spacing=1/256" --set "body.right.lattice.spacing=(1/128, 1/256, 1/256)"
fi
