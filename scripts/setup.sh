#!/usr/bin/env bash
# Installs the Debian packages spherig needs, only those missing (idempotent), then configures
# and builds into build/ (or $SPHERIG_BUILD_DIR). Extra arguments go to cmake's configure step.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake ninja-build pkg-config
  libceres-dev libopenmesh-dev libglm-dev libtinygltf-dev libembree-dev libtbb-dev
  libgtest-dev libbenchmark-dev nlohmann-json3-dev libcli11-dev libstb-dev libcgal-dev
  assimp-testmodels python3-matplotlib python3-pip
  clang-14 libfuzzer-14-dev libclang-rt-14-dev)  # the last three: scripts/fuzz.sh
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# Node.js and npm (for the three.js skinning reference): any installation on PATH will do
# (some machines carry a nodejs package that bundles npm); else Debian's.
command -v node >/dev/null && command -v npm >/dev/null || missing+=(nodejs npm)
if ((${#missing[@]})); then
  echo "spherig setup: installing ${missing[*]}"
  sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

build_dir="${SPHERIG_BUILD_DIR:-build}"
# The MPFB2 rigs for the MakeHuman import tests (optional: skipped without network).
bash scripts/fetch_mpfb2.sh "$build_dir/mpfb2" || true
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@" >/dev/null
cmake --build "$build_dir" --parallel "$(nproc)"
