#!/usr/bin/env bash
# What strength costs: the Prater scene (workflows/validation/prater_6061_rz.ej,
# 16 034 rings at 10 CPPR, DISPH) with its von Mises strength and without it
# (the same scene, the `strength` line removed), over the first 2 us, on one
# thread. The two runs alternate, ROUNDS times (default 3), so that both see
# the same machine; each round's seconds per step (wall and CPU), total and
# by part, come from `ejecta run --stats`, and the medians are printed with the ratio.
# Not a test: it measures. Usage: scripts/bench_strength.sh [SCHEME]
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked -q
bin=target/release/ejecta
scheme=${1:-disph}
rounds=${ROUNDS:-3}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
grep -v '^  strength ' workflows/validation/prater_6061_rz.ej > "$out/strengthless.ej"
cp workflows/validation/prater_6061_rz.ej "$out/strength.ej"

run() { # case round
  "$bin" run "$out/$1.ej" -q --output "$out/$1_$2" --checkpoint-dir "$out/$1_$2.ck" --threads 1 --stats \
    --set "simulation.scheme=$scheme" --set "run.end_time=2 us" --set "output.every=1 us" > "$out/$1_$2.stats"
  awk '$1 == "wall_seconds" { w = $2 } $1 == "cpu_seconds" { c = $2 } $1 == "steps" { n = $2 }
    END { print "seconds_per_step", w / n; print "cpu_seconds_per_step", c / n }' \
    "$out/$1_$2.stats" >> "$out/$1_$2.stats"
  rm -rf "$out/$1_$2" "$out/$1_$2.ck"
}

# median CASE KEY: the median over the rounds of a --stats figure.
median() {
  for r in $(seq "$rounds"); do awk -v k="$2" '$1 == k { print $2 }' "$out/$1_$r.stats"; done |
    sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'
}

for r in $(seq "$rounds"); do
  run strengthless "$r"
  run strength "$r"
done
echo "== $(nproc) cores; $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); $scheme, 1 thread, median of $rounds"
for key in seconds_per_step cpu_seconds_per_step seconds_per_step_neighbours seconds_per_step_density seconds_per_step_force seconds_per_step_integration; do
  a=$(median strengthless "$key")
  b=$(median strength "$key")
  awk -v k="$key" -v a="$a" -v b="$b" 'BEGIN { printf "%-30s without %.6f s  with %.6f s  ratio %.3f\n", k, a, b, (a > 0 ? b / a : 0) }'
done
echo "steps: without $(median strengthless steps), with $(median strength steps)"
