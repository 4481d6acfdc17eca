#!/usr/bin/env bash
# The Khronos Sample Renderer's own distance from the exact integral (docs/rendering.md#exact-
# integral): the harness's spheres exported by `hdgltf bench render --exact --exact-export`,
# rendered by the Khronos renderer through the scene's camera with its environment rotation
# at 0 (hdgltf's -90: the image read unrotated), then compared with the exact answer at the
# same pixels by `--exact-external`. About 2-3 minutes per sphere on 2 cores. The Khronos
# renderer reads Radiance .hdr only: any other environment (.exr) is first written as
# OUT_DIR/env/NAME.hdr by oiiotool, and both renderers and the exact answer use that file.
# Usage: testenv/khronos/exact.sh BUILD_DIR OUT_DIR ENV.hdr|ENV.exr... [-- "material" ...]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=$(cd "$1" && pwd)
mkdir -p "$2"
out=$(cd "$2" && pwd)
shift 2
envs=() materials=()
mkdir -p "$out/env"
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
  case "$1" in
    *.hdr) envs+=("$(cd "$(dirname "$1")" && pwd)/$(basename "$1")") ;;
    *) hdr="$out/env/$(basename "${1%.*}").hdr"
       oiiotool "$1" -d float -o "$hdr"
       envs+=("$hdr") ;;
  esac
  shift
done
[ "${1:-}" = "--" ] && shift
materials=("$@")
[ ${#materials[@]} -gt 0 ] || materials=("lambert" "dielectric r0.30" "metal r0.30" "metal r1.00" "velvet sheen r0.30")
corpus=${HDGLTF_CORPUS:-$root/../shared/corpus}
cd "$here"
[ -d node_modules/@khronosgroup/gltf-viewer ] || npm install --no-audit --no-fund
mkdir -p "$out/scenes" "$out/khronos"
args=(--exact --exact-real-only --exact-size 128 --exact-stride 4)
for e in "${envs[@]}"; do args+=(--exact-env "$e"); done
for m in "${materials[@]}"; do args+=(--exact-material "$m"); done
"$build/bin/hdgltf" bench render "${args[@]}" --exact-export "$out/scenes" > /dev/null
for e in "${envs[@]}"; do
  stem=$(basename "${e%.*}" | sed 's/[^A-Za-z0-9.-]/_/g')
  jobs=()
  for m in "${materials[@]}"; do
    f=$(echo "$m" | sed 's/[^A-Za-z0-9.-]/_/g')
    jobs+=("$f=$out/scenes/$f.glb")
  done
  node render.mjs --out "$out/khronos/$stem" --env "$e" --luts "$corpus/khronos-luts" --width 128 --height 128 \
    --gltf-camera --env-rotation 0 "${jobs[@]}"
done
"$build/bin/hdgltf" bench render "${args[@]}" --exact-external "$out/khronos" --table "$out/exact_khronos.md"
