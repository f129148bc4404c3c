#!/usr/bin/env bash
# Fails when a results table in docs/results/ no longer describes the code:
# for each table it reads the provenance line (format: scripts/lib/provenance.sh)
# and fails, naming the table, its revision and the changed files, when
#   - the table has no provenance line;
#   - it was made from a tree with uncommitted changes ("-dirty");
#   - its revision is not in this clone (unknown, or cut off by a shallow clone);
#   - the measured code changed between its revision and HEAD: src/, Cargo.toml,
#     Cargo.lock, the generating script with the inputs it names on a
#     "# measures:" line, and the workflows its runs read (measured_paths);
#     changes of comment lines alone do not count (changed_since).
# The fix is to regenerate the table with the command its provenance names.
set -uo pipefail
cd "$(dirname "$0")/.."

# measured_paths COMMAND: what the table's numbers depend on: the code
# (src/, Cargo.toml, Cargo.lock); the generating script, the libraries it
# sources and the inputs it names on a "# measures:" line; and the workflows
# its runs read (workflow_inputs). `ejecta study` reads its plan (--plan,
# default workflows/study) and the workflows the plan's campaigns name.
measured_paths() {
  local script plan
  echo src Cargo.toml Cargo.lock
  if [[ $1 == "ejecta study"* ]]; then
    plan=$(sed -n 's/.*--plan[ =]\([^ ]*\).*/\1/p' <<< "$1")
    plan=${plan:-workflows/study}
    echo "$plan"
    workflow_inputs "$plan"
    return 0
  fi
  script=$(grep -o 'scripts/[A-Za-z0-9_./-]*\.sh' <<< "$1" | head -1)
  [ -n "$script" ] || { echo workflows; return 0; }
  echo "$script"
  [ -f "$script" ] || { echo workflows; return 0; }
  local -a inputs
  # shellcheck disable=SC2207
  inputs=($(grep -o 'scripts/lib/[a-z_]*\.sh' "$script" | grep -v provenance.sh) $(sed -n 's/^# measures: *//p' "$script"))
  printf '%s\n' ${inputs[@]+"${inputs[@]}"}
  workflow_inputs "$script" ${inputs[@]+"${inputs[@]}"}
}

# workflow_inputs PATH...: the workflow files that the files at PATH (or
# under it) read: every literal workflows/….ej or .ejc path they contain;
# for a script that sources scripts/lib/impacts.sh, the scene of each
# `run NAME SCENE` (workflows/impacts/SCENE.ej); for a campaign (.ejc), the
# `workflow "…"` it names, relative to itself.
workflow_inputs() {
  local f
  while IFS= read -r f; do
    grep -hoE '(^|[^A-Za-z0-9_./-])workflows/[A-Za-z0-9_./-]*\.ejc?' "$f" | sed 's/^[^w]//'
    if grep -q 'scripts/lib/impacts\.sh' "$f"; then
      grep -o '\(^\|[;&|]\) *run [^ ]* [a-z0-9_]*' "$f" | awk '{ print "workflows/impacts/" $NF ".ej" }'
    fi
    if [[ $f == *.ejc ]]; then
      sed -n 's/^ *workflow "\([^"]*\)".*/\1/p' "$f" | while IFS= read -r w; do
        realpath -m --relative-to=. "$(dirname "$f")/$w"
      done
    fi
  done < <(find "$@" -type f 2>/dev/null) | sort -u
}

# changed_since REV PATH...: the files under PATH whose code changed between
# REV and HEAD. A change of comment lines only (`//` in Rust, `#` in
# scripts and workflows) changes no result, so it does not count.
changed_since() {
  local rev=$1 f comment
  shift
  git diff --name-only "$rev" HEAD -- "$@" | while IFS= read -r f; do
    comment='^[[:space:]]*#'
    [[ $f == *.rs ]] && comment='^[[:space:]]*//'
    if [ -n "$(git diff --numstat -I "$comment" "$rev" HEAD -- "$f")" ]; then echo "$f"; fi
  done
}

# check TABLE: prints why the table is stale and returns 1, or returns 0.
check() {
  local table=$1 line rev command changed
  line=$(grep -m1 '^Provenance: revision ' "$table")
  if [ -z "$line" ]; then
    echo "$table: no provenance line (format: scripts/lib/provenance.sh); regenerate it"
    return 1
  fi
  rev=$(sed -n 's/^Provenance: revision \([0-9a-f]*\)\(-dirty\)\{0,1\},.*/\1\2/p' <<< "$line")
  command=$(sed -n 's/.*command: `\(.*\)`.*/\1/p' <<< "$line")
  if [ -z "$rev" ] || [ -z "$command" ]; then
    echo "$table: malformed provenance line: $line"
    return 1
  fi
  if [[ $rev == *-dirty ]]; then
    echo "$table: made from uncommitted changes (revision $rev); commit, then regenerate: $command"
    return 1
  fi
  if ! git cat-file -e "$rev^{commit}" 2>/dev/null; then
    if [ "$(git rev-parse --is-shallow-repository)" = true ]; then
      echo "$table: revision $rev is not in this shallow clone; run \`git fetch --unshallow\` and check again"
    else
      echo "$table: revision $rev is unknown to git; regenerate: $command"
    fi
    return 1
  fi
  # shellcheck disable=SC2046
  changed=$(changed_since "$rev" $(measured_paths "$command"))
  if [ -n "$changed" ]; then
    echo "$table: the measured code changed since revision $rev:"
    sed 's/^/    /' <<< "$changed"
    echo "  regenerate: $command"
    return 1
  fi
}

status=0
found=0
for table in docs/results/*.md; do
  [ -e "$table" ] || continue
  found=1
  check "$table" || status=1
done
[ "$found" = 1 ] || { echo "no tables in docs/results/"; exit 1; }
[ "$status" = 0 ] && echo "every table in docs/results/ matches the measured code at HEAD"
exit "$status"
