#!/usr/bin/env bash
# Installs the Debian 12 packages hdgltf needs to build, test and render headless.
# Idempotent and non-interactive: packages already present are not touched.
# Usage: bash testenv/setup.sh             (as root, or with sudo available)
#        bash testenv/setup.sh --khronos   also chromium and nodejs/npm for the Khronos
#                                          Sample Renderer cross-check (testenv/khronos/)
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libopenimageio-dev openimageio-tools libopencolorio-dev
  libtinygltf-dev nlohmann-json3-dev libglm-dev libosd-dev libtbb-dev
  libepoxy-dev libegl-dev libopengl-dev libegl-mesa0 libgl1-mesa-dri
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev
  glslang-tools
  python3-dev python3-numpy pybind11-dev
  clang libclang-rt-14-dev
  libdraco-dev libmeshoptimizer-dev
  libssl-dev
  slurm-wlm munge
)
if [ "${1:-}" = "--khronos" ]; then
  packages+=(chromium)
  # node and npm may come from elsewhere than Debian (e.g. NodeSource, which bundles npm).
  command -v node >/dev/null 2>&1 || packages+=(nodejs)
  command -v npm >/dev/null 2>&1 || packages+=(npm)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup: done"
