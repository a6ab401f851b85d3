#!/usr/bin/env bash
# Installs every build and run dependency of the MICE toolkit from Debian
# packages. Safe to run repeatedly: it installs only what is missing.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev libsuitesparse-dev libnlopt-cxx-dev libnlopt-dev libboost-math-dev
  catch2 libgnuplot-iostream-dev libboost-iostreams-dev libboost-filesystem-dev gnuplot-nox
  libmujoco-dev libopenmpi-dev openmpi-bin
  libcli11-dev nlohmann-json3-dev libfmt-dev
  libgmp-dev libmpfr-dev  # `mice prove --certify`: exact rationals (Boost.Multiprecision on GMP), MPFR's directed rounding
  python3-minimal  # the JSON checks of tests/proofs_check/bound_cli.sh and tests/deep/train/*.sh
)
# `install-deps.sh --fuzz` (make fuzz) adds clang, its libFuzzer runtime and its OpenMP.
if [ "${1:-}" = "--fuzz" ]; then
  packages+=(clang libclang-rt-dev libomp-dev)
fi

# Collect the packages dpkg does not report as installed.
missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
