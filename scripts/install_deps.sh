#!/usr/bin/env bash
# Installs the Debian packages tearlab needs, idempotently. Extra package names given as
# arguments are installed too (scripts/fuzz.sh: clang and the libFuzzer runtime).
# Checks each package with dpkg-query first; runs `apt-get update` only when
# the package lists are missing, a package is unknown, or the first install fails.
set -euo pipefail

PKGS=(
  cmake g++ pkg-config ninja-build
  libpetsc-real-dev openmpi-bin libopenmpi-dev
  libeigen3-dev libgmsh-dev libvtk9-dev zlib1g-dev
  libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev
  libgtest-dev libbenchmark-dev
  python3-numpy python3-matplotlib python3-vtk9
  xvfb xauth ffmpeg  # tearlab render: an X server for VTK's OpenGL renderer, MP4 of a frame sequence
  # the serial OpenBLAS takes the libblas.so.3/liblapack.so.3 alternatives from the reference BLAS
  # (higher priority): MUMPS' LU in the FEM's Newton steps runs 2.1x faster (docs/fem.md); serial,
  # so a run is deterministic (one thread, no run-to-run change of the reduction order)
  libopenblas0-serial
  # the reference beside the shell benchmarks: bench/calculix_reference.py runs CalculiX 2.20 on
  # this machine (bench/shell_time_to_accuracy.py prints its times next to tearlab's)
  calculix-ccx
)
PKGS+=("$@")

missing=()
for p in "${PKGS[@]}"; do
  st=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [ "$st" = "install ok installed" ] || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
echo "[tearlab] installing ${#missing[@]} Debian package(s): ${missing[*]}"

lists_present() { compgen -G "/var/lib/apt/lists/*_Packages*" >/dev/null; }
all_known() { for p in "${missing[@]}"; do apt-cache show "$p" >/dev/null 2>&1 || return 1; done; }

if ! lists_present || ! all_known; then
  $SUDO apt-get update -q
fi
if ! $SUDO apt-get install -y -q -o DPkg::Lock::Timeout=300 --no-install-recommends "${missing[@]}"; then
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q -o DPkg::Lock::Timeout=300 --no-install-recommends "${missing[@]}"
fi
