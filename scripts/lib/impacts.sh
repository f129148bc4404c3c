# Shared by scripts/seed_figures.sh and scripts/impact_production.sh: run an
# impact scene with one scheme, analyse it, and print its table row.

# prepare OUT: sets $out (the results folder), $bin (a fresh release build)
# and $revision (the code's revision, scripts/lib/provenance.sh).
prepare() {
  out=$1
  revision=$(provenance_revision)
  mkdir -p "$out" docs/results
  cargo build --release --locked -q
  bin=target/release/ejecta
}

# run NAME SCENE SCHEME [--set ...]: snapshots and analysis in $out/NAME_SCHEME/.
run() {
  local name=$1 scene=$2 scheme=$3
  shift 3
  local dir="$out/${name}_$scheme" start end
  local -a set_scheme=(--set "simulation.scheme=$scheme")
  # `ssph_continuity`: standard SPH with the density from the continuity equation.
  if [ "$scheme" = ssph_continuity ]; then
    set_scheme=(--set "simulation.scheme=ssph" --set "simulation.scheme.density=continuity")
  fi
  start=$(date +%s.%N)
  rm -f "$dir/failed" "$dir/revision"
  if ! "$bin" run -q "workflows/impacts/$scene.ej" --output "$dir" --checkpoint-dir "$dir/checkpoints" --force \
    "${set_scheme[@]}" "$@" ${extra[@]+"${extra[@]}"} > "$dir.log" 2>&1; then
    # A numerical failure is a result: the table shows it, the other runs go on.
    grep -m1 '^error:' "$dir.log" | sed 's/^error: //' > "$dir/failed" || true
    [ -s "$dir/failed" ] || { cat "$dir.log"; return 1; }
  fi
  end=$(date +%s.%N)
  awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f\n", b - a }' > "$dir/wall_seconds"
  echo "$revision" > "$dir/revision"
  "$bin" analyze "$dir" > /dev/null
  local note=""
  [ -f "$dir/failed" ] && note=" (stopped: $(cat "$dir/failed"))"
  echo "$name $scheme: $(cat "$dir/wall_seconds") s$note"
}

# want NAME SCHEME: whether $ONLY (run names, or NAME_SCHEME) asks for this
# run; an empty $ONLY asks for all.
want() { [ -z "${ONLY:-}" ] || [[ " $ONLY " == *" $1 "* ]] || [[ " $ONLY " == *" $1_$2 "* ]]; }

last() { ls "$1"/snapshot_*.h5 | tail -1; }

# cell DIR KEY: a value of the report's table.
cell() { awk -F'|' -v k="| $2" 'index($0, k) == 1 { gsub(/^ +| +$/, "", $3); print $3 }' "$1/impact_report.md"; }

table_header() {
  echo "| run | scheme | CPPR | particles | steps | t_end | P_cc | P_cc within a/4 | n (d/a 4–10) | crater depth | crater radius | rim height | ejected mass | ejected beyond 2 crater radii | contact gap | energy | energy injected / KE0 | wall |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
}

# row NAME SCHEME: one table row from the run's log and report; a run made
# by another revision than $revision (read back from an earlier invocation)
# is marked stale with its revision.
row() {
  local d="$out/${1}_$2" t_end cppr particles steps made name=$1
  made=$(cat "$d/revision" 2>/dev/null || echo unknown)
  [ "$made" = "$revision" ] || name="$1 (stale: revision $made)"
  t_end=$(sed -n 's/.*to t = \([^ ]*\) s\..*/\1/p' "$d/impact_report.md")
  cppr=$(sed -n 's/.*, \([0-9.]*\) cells per projectile radius.*/\1/p' "$d/impact_report.md")
  particles=$(sed -n 's/.*: \([0-9]*\) particles, \([0-9]*\) steps.*/\1/p' "$d.log" | tail -1)
  steps=$(sed -n 's/.*: \([0-9]*\) particles, \([0-9]*\) steps.*/\2/p' "$d.log" | tail -1)
  if [ -f "$d/failed" ]; then
    echo "| $name | $2 | $cppr | | | $t_end s | stopped: $(cat "$d/failed") |||||||||| $(cat "$d/wall_seconds") s |"
    return
  fi
  echo "| $name | $2 | $cppr | $particles | $steps | $t_end s | $(cell "$d" "P_cc (") | $(cell "$d" "P_cc of the tracers" | sed 's/ (.*//') | $(cell "$d" "n (P") | $(cell "$d" "crater depth") | $(cell "$d" "crater radius") | $(cell "$d" "rim height") | $(cell "$d" "ejected mass") | $(cell "$d" "of it beyond two crater radii") | $(cell "$d" "projectile–target contact gap" | sed 's/ (.*//') | $(cell "$d" "total energy" | sed 's/.*(error \(.*\))/error \1/') | $(cell "$d" "energy injected by floors" | sed 's/.*(\([^ ]*\) of the initial.*/\1/') | $(cat "$d/wall_seconds") s |"
}
