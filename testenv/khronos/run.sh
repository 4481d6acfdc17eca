#!/usr/bin/env bash
# Re-renders the Khronos Sample Renderer baselines in testenv/baselines/khronos/ (about 75 s
# per scene at its default IBL quality on a 2-core CPU). Needs node/npm and chromium
# (testenv/setup.sh --khronos installs them) and ../shared/corpus.
# Usage: testenv/khronos/run.sh BUILD_DIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${1:-$root/build/default}
corpus=${HDGLTF_CORPUS:-$root/../shared/corpus}
[ -d "$corpus" ] || { echo "run.sh: no corpus at $corpus" >&2; exit 1; }
cd "$here"
[ -d node_modules/@khronosgroup/gltf-viewer ] || npm install --no-audit --no-fund
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$build/bin/hdgltf_scenegen" spheres "$work/sphere_grid.glb"
"$build/bin/hdgltf_scenegen" alpha "$work/alpha_modes.glb"
"$build/bin/hdgltf_scenegen" sheen "$work/sheen.glb"
"$build/bin/hdgltf_scenegen" specgloss "$work/specular_glossiness.glb"
"$build/bin/hdgltf_scenegen" iridescence "$work/iridescence.glb"
"$build/bin/hdgltf_scenegen" anisotropy "$work/anisotropy.glb"
"$build/bin/hdgltf_scenegen" transmission "$work/transmission.glb"
node render.mjs --out "$root/testenv/baselines/khronos" --env "$corpus/gltf-transform/royal_esplanade_1k.hdr" \
  --luts "$corpus/khronos-luts" --width 256 --height 256 \
  damaged_helmet="$corpus/gltf-transform/DamagedHelmet.glb" sphere_grid="$work/sphere_grid.glb" alpha_modes="$work/alpha_modes.glb" sheen="$work/sheen.glb" specular_glossiness="$work/specular_glossiness.glb" \
  iridescence="$work/iridescence.glb" anisotropy="$work/anisotropy.glb" transmission="$work/transmission.glb"
