# Provenance of a generated results table (docs/results/*.md): sourced by
# the scripts that write one. Every table carries one line, near its top,
# in exactly this format (scripts/check_results.sh reads it back):
#
#   Provenance: revision <12-hex>[-dirty], <ISO 8601 UTC date>, <N> cores (<CPU model>), command: `<command>`
#
# - revision: `git rev-parse --short=12 HEAD`; "-dirty" when the tree held
#   changes not committed (tracked or untracked, docs/results/ excepted, so
#   that the tables a regeneration writes one after another do not mark the
#   next one);
# - date: `date -u +%Y-%m-%dT%H:%M:%SZ` when the table was written;
# - cores: `nproc`; CPU model: the first "model name" of /proc/cpuinfo;
# - command: the exact command line that made the table, with the
#   environment variables that changed its runs (for example SEED_SETS).
#
# Writers in Rust (`ejecta study`) print the same line with the same fields.

# provenance_revision: the revision, with "-dirty" if the tree has changes.
provenance_revision() {
  local rev
  rev=$(git rev-parse --short=12 HEAD)
  if [ -n "$(git status --porcelain -- ':/' ':(top,exclude)docs/results' 2>/dev/null)" ]; then
    rev="$rev-dirty"
  fi
  echo "$rev"
}

# provenance_machine: "<N> cores (<CPU model>)".
provenance_machine() {
  local model
  model=$(sed -n 's/^model name[[:space:]]*: *//p' /proc/cpuinfo 2>/dev/null | head -1)
  echo "$(nproc) cores (${model:-unknown CPU})"
}

# provenance_line COMMAND: the table's provenance line.
provenance_line() {
  echo "Provenance: revision $(provenance_revision), $(date -u +%Y-%m-%dT%H:%M:%SZ), $(provenance_machine), command: \`$1\`"
}
