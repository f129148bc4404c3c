#!/usr/bin/env bash
# Creates (idempotently) the Python environment for the analysis scripts and
# the Python checks: .venv at the repository root with h5py, matplotlib and
# yt from PyPI. Prints the path of the environment's python on stdout (all
# else goes to stderr), so `PY=$(bash scripts/python-env.sh)` works.
# PYTHON selects the interpreter (default python3, 3.9 or newer).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$root/.venv"
python="${PYTHON:-python3}"
packages=(h5py matplotlib yt)

has_pip() { [ -x "$venv/bin/python" ] && "$venv/bin/python" -m pip --version >/dev/null 2>&1; }

if ! has_pip; then
  rm -rf "$venv"
  if ! "$python" -m venv "$venv" >&2; then
    # Debian's python3 has no ensurepip without the python3-venv package:
    # make the venv without pip and install pip into it with the system pip.
    echo "python-env: retrying without ensurepip" >&2
    rm -rf "$venv"
    "$python" -m venv --without-pip "$venv" >&2
    "$python" -m pip --python "$venv/bin/python" install --quiet pip >&2 || {
      echo "python-env: cannot install pip into $venv; install python3-venv" \
        "(apt-get install python3-venv) or python3-pip and retry" >&2
      exit 1
    }
  fi
fi

if ! "$venv/bin/python" -c "import h5py, matplotlib, yt" >/dev/null 2>&1; then
  echo "python-env: installing ${packages[*]} into $venv" >&2
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --upgrade pip >&2
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check "${packages[@]}" >&2
fi

echo "$venv/bin/python"
