#!/usr/bin/env bash
# Installs every build and test dependency from Debian 12's archive. Safe to run again.
set -euo pipefail
PKGS=(build-essential cmake pkg-config git
      libopencv-dev libceres-dev libeigen3-dev
      libcli11-dev nlohmann-json3-dev libfmt-dev libzip-dev zlib1g-dev libturbojpeg0-dev
      libhdf5-dev libwebp-dev liblz4-dev libtorch-dev libgloo-dev
      libgtest-dev libgmock-dev libbenchmark-dev gnuplot-nox libssl-dev
      python3-dev python3-numpy pybind11-dev python3-pytest)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PKGS[@]} packages already installed"
  exit 0
fi
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
