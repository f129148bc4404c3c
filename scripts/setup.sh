#!/usr/bin/env bash
# Installs the system packages ejecta needs: MPICH, HDF5 (serial and MPICH
# builds), libclang (bindgen for mpi-sys), pkg-config, and the DejaVu font
# that `ejecta render` labels pictures with. Idempotent: packages
# already present are not reinstalled. Run as root, or as a user with sudo.
set -euo pipefail

packages=(pkg-config libclang-dev mpich libmpich-dev libhdf5-dev libhdf5-mpich-dev hdf5-tools fonts-dejavu-core)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: system packages already installed (${packages[*]})"
else
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

command -v cargo-nextest >/dev/null 2>&1 || cargo nextest --version >/dev/null 2>&1 || {
  echo "setup: installing cargo-nextest"
  cargo install --locked cargo-nextest
}
echo "setup: done"
