#!/usr/bin/env bash
# Command-line tests: the hdgltf binary as users run it, including plugin discovery through
# plugInfo.json. Usage: cli_test.sh HDGLTF SCENEGEN LIBSCHEMA PLUGINDIR WORKDIR
set -u
hdgltf=$1 scenegen=$2 libschema=$3 plugindir=$4 work=$5
rm -rf "$work"; mkdir -p "$work"
source "$(dirname "$0")/check.sh"
expect_exit() {  # expect_exit CODE PATTERN COMMAND...: exit code and one-line stderr match
  local code=$1 pattern=$2; shift 2
  local err rc
  err=$("$@" 2>&1 >/dev/null); rc=$?
  [ "$rc" -eq "$code" ] || { echo "exit $rc, expected $code: $err"; return 1; }
  [ -z "$pattern" ] || echo "$err" | grep -q -- "$pattern" || { echo "stderr lacks '$pattern': $err"; return 1; }
}
png_ok() { [ -s "$1" ] && [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ]; }

# 1. The embedded demo renders to a PNG.
check demo_png bash -c "'$hdgltf' render -o '$work/demo.png' --width 320 --height 180 -q && [ -s '$work/demo.png' ]"
check demo_png_signature png_ok "$work/demo.png"

# 2. A generated file on disk (.gltf + .bin + .png beside it) renders.
"$scenegen" quad "$work/quad.gltf" >/dev/null
check file_render bash -c "'$hdgltf' render '$work/quad.gltf' -o '$work/quad.png' --width 64 --height 64 -q && [ -s '$work/quad.png' ]"

# 3. EXR holds every requested AOV as channels.
check exr_aovs bash -c "'$hdgltf' render '$work/quad.gltf' -o '$work/quad.exr' --aov color,depth,normal,primId --width 32 --height 32 -q &&
  info=\$(oiiotool --info -v '$work/quad.exr') && for c in R G B A Z N.X N.Y N.Z primId; do echo \"\$info\" | grep 'channel list' | grep -qw \"\$c\" || exit 1; done"

# 4. Same input and options: byte-identical output.
check deterministic_exr bash -c "'$hdgltf' render -o '$work/a.exr' --aov color,depth --width 32 --height 24 -q && '$hdgltf' render -o '$work/b.exr' --aov color,depth --width 32 --height 24 -q && cmp '$work/a.exr' '$work/b.exr'"
check deterministic bash -c "'$hdgltf' render -o '$work/a.png' --width 64 --height 48 -q && '$hdgltf' render -o '$work/b.png' --width 64 --height 48 -q && cmp '$work/a.png' '$work/b.png'"

# 5. Errors: one line, naming the file; documented exit codes.
check missing_input expect_exit 1 "nosuch.glb: no such file" "$hdgltf" render "$work/nosuch.glb" -o "$work/x.png"
check bad_extension expect_exit 2 "must end in .png or .exr" "$hdgltf" render -o "$work/x.jpg"
check usage_error expect_exit 2 "" "$hdgltf" render --width -5 -o "$work/x.png"
printf '{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":3}]}' > "$work/badmesh.gltf"
check bad_gltf expect_exit 1 "badmesh.gltf: /nodes/0/mesh" "$hdgltf" render "$work/badmesh.gltf" -o "$work/x.png"
check unknown_camera expect_exit 1 "no camera 'nope'" "$hdgltf" render --camera nope -o "$work/x.png"
# Scenes by index or name; --time poses animations (the demo has none: same image).
check scene_index bash -c "'$hdgltf' render --scene 0 -o '$work/s0.png' --width 64 --height 48 -q && cmp '$work/s0.png' '$work/a.png'"
check scene_name expect_exit 1 "no scene named 'nope'" "$hdgltf" render --scene nope -o "$work/x.png"
check time_static bash -c "'$hdgltf' render --time 0.5 -o '$work/t.png' --width 64 --height 48 -q && cmp '$work/t.png' '$work/a.png'"
check time_negative expect_exit 2 "" "$hdgltf" render --time -1 -o "$work/x.png"

# 5b. info and validate read scenes without rendering; a batch never stops at a bad file.
check info_json bash -c "'$hdgltf' info '$work/quad.gltf' --json | grep -q '\"texturesToDecode\"' && '$hdgltf' info '$work/quad.gltf' --json | grep -q 'srgb_texture'"
check validate_ok expect_exit 0 "" "$hdgltf" validate "$work/quad.gltf"
# The image codec (OpenImageIO and its ~250 libraries) loads only where an image is decoded,
# read or written: not for info on a textured scene, but for a render's output.
check codec_not_loaded_by_info bash -c "! (LD_DEBUG=files '$hdgltf' info '$work/quad.gltf' 2>&1 >/dev/null | grep -q 'file=libOpenImageIO')"
check codec_loaded_to_write bash -c "LD_DEBUG=files '$hdgltf' render '$work/quad.gltf' -o '$work/codec.png' --width 16 --height 16 -q 2>&1 | grep -q 'file=libOpenImageIO'"
check validate_bad expect_exit 1 "" "$hdgltf" validate "$work/badmesh.gltf"
mkdir -p "$work/batch/sub"; cp "$work/quad.gltf" "$work/quad.bin" "$work"/quad_*.png "$work/batch/"; cp "$work/badmesh.gltf" "$work/batch/sub/"
check validate_batch bash -c "'$hdgltf' validate '$work/batch' -j 2 > '$work/batch.log'; [ \$? -eq 1 ] && grep -q '2 files, 1 valid, 1 invalid' '$work/batch.log' && grep -q 'badmesh.gltf: /nodes/0/mesh' '$work/batch.log'"
check validate_json bash -c "'$hdgltf' validate '$work/batch' --json | grep -q '\"invalid\": 1'"

check validate_glob bash -c "'$hdgltf' validate '$work/batch/*.gltf' > '$work/glob.log'; [ \$? -eq 0 ] && grep -q '1 files, 1 valid, 0 invalid' '$work/glob.log'"
check validate_progress_lines bash -c "'$hdgltf' validate '$work/batch' 2>&1 >/dev/null | grep -q '^\[2/2\]'"

# 5c. convert: USD ASCII / MaterialX / JSON with textures beside the output; batch mode.
check convert_usda bash -c "'$hdgltf' convert '$work/quad.gltf' '$work/conv/quad.usda' && head -1 '$work/conv/quad.usda' | grep -q '#usda 1.0' && grep -q 'UsdUVTexture' '$work/conv/quad.usda' && ls '$work/conv/quad_textures/' | grep -q png"
check convert_mtlx bash -c "'$hdgltf' convert '$work/quad.gltf' '$work/conv/quad.mtlx' && grep -q '<gltf_pbr ' '$work/conv/quad.mtlx'"
check convert_json bash -c "'$hdgltf' convert '$work/quad.gltf' '$work/conv/quad.json' && grep -q '\"rprims\"' '$work/conv/quad.json'"
check convert_bad_format expect_exit 2 "unknown output format" "$hdgltf" convert "$work/quad.gltf" "$work/conv/quad.obj"
check convert_bad_input expect_exit 1 "badmesh.gltf: /nodes/0/mesh" "$hdgltf" convert "$work/badmesh.gltf" "$work/conv/bad.usda"
check convert_batch bash -c "'$hdgltf' convert '$work/batch' --out-dir '$work/conv/batch' --format json -j 2 > '$work/convbatch.log'; [ \$? -eq 1 ] && grep -q '2 files, 1 converted, 1 failed' '$work/convbatch.log' && [ -s '$work/conv/batch/quad.json' ]"
for sub in render info validate convert bench; do
  check "help_$sub" bash -c "'$hdgltf' $sub --help | grep -qi usage"
done

# 6. Color: $OCIO / --ocio-config select another config (a studio-style ACES config works
#    and changes the output); a missing or broken config is an error, not a fallback.
studio="$(dirname "$0")/data/studio_aces.ocio"
"$hdgltf" render -o "$work/default_cfg.png" --width 64 --height 36 -q
check ocio_env_studio bash -c "OCIO='$studio' '$hdgltf' render -o '$work/studio.png' --width 64 --height 36 -q && ! cmp -s '$work/default_cfg.png' '$work/studio.png'"
check ocio_flag_studio bash -c "'$hdgltf' render -o '$work/studio2.png' --ocio-config '$studio' --width 64 --height 36 -q && cmp '$work/studio.png' '$work/studio2.png'"
check ocio_missing expect_exit 1 "nosuch.ocio: OCIO config not found" "$hdgltf" render -o "$work/x.png" --ocio-config "$work/nosuch.ocio"
printf 'ocio_profile_version: 2.1\ncolorspaces: [\n' > "$work/broken.ocio"
check ocio_broken expect_exit 1 "broken.ocio: broken OCIO config" env OCIO="$work/broken.ocio" "$hdgltf" render -o "$work/x.png"
check ocio_bad_view expect_exit 1 "has no view 'Nope'" "$hdgltf" render -o "$work/x.png" --view Nope
check view_changes_output bash -c "'$hdgltf' render -o '$work/aces.png' --view 'ACES 1.0 - SDR Video' --width 64 --height 36 -q && ! cmp -s '$work/default_cfg.png' '$work/aces.png'"
check exr_colorspace bash -c "'$hdgltf' render -o '$work/cg.exr' --working-space acescg --width 16 --height 16 -q && oiiotool --info -v '$work/cg.exr' | grep -q 'hdgltf:colorSpace: \"acescg\"'"

# Image-based lighting and the reference mode.
"$scenegen" spheres "$work/spheres.glb" >/dev/null
oiiotool --pattern constant:color=0.8,0.9,1.0 32x16 3 -d float -o "$work/env.exr" >/dev/null 2>&1
check env_render bash -c "'$hdgltf' render '$work/spheres.glb' --env '$work/env.exr' --env-intensity 1.5 --env-rotation 30 -o '$work/env.exr.png' --width 48 --height 48 -q && [ -s '$work/env.exr.png' ]"
check env_missing expect_exit 2 "nope.hdr" "$hdgltf" render --env "$work/nope.hdr" -o "$work/x.png"
echo "not an image" > "$work/bad.hdr"
check env_unreadable expect_exit 1 "bad.hdr" "$hdgltf" render --env "$work/bad.hdr" -o "$work/x.png" --width 8 --height 8
check reference_noise bash -c "'$hdgltf' render '$work/spheres.glb' --reference 16 -o '$work/ref.png' --width 32 --height 32 | grep -q 'estimated noise'"
check reference_noise_target bash -c "'$hdgltf' render '$work/spheres.glb' --reference 2048 --reference-noise 0.2 -o '$work/refn.png' --width 24 --height 24 | grep -q 'noise target met'"
check reference_noise_needs_reference bash -c "! '$hdgltf' render '$work/spheres.glb' --reference-noise 0.2 -o '$work/refn2.png' 2>/dev/null"
check deterministic_reference bash -c "'$hdgltf' render '$work/spheres.glb' --reference 8 -o '$work/r1.png' --width 24 --height 24 -q && '$hdgltf' render '$work/spheres.glb' --reference 8 -o '$work/r2.png' --width 24 --height 24 -q && cmp '$work/r1.png' '$work/r2.png'"
check ibl_multiscatter bash -c "'$hdgltf' render '$work/spheres.glb' --ibl-multiscatter -o '$work/ms.exr' --width 16 --height 16 -q && oiiotool --info -v '$work/ms.exr' | grep -q 'IBL multiple scattering'"
check specular_samples bash -c "'$hdgltf' render '$work/spheres.glb' --env '$work/env.exr' -o '$work/ss64.exr' --width 24 --height 24 -q && '$hdgltf' render '$work/spheres.glb' --env '$work/env.exr' --env-specular-samples 0 -o '$work/ss0.exr' --width 24 --height 24 -q && ! cmp -s '$work/ss64.exr' '$work/ss0.exr' && oiiotool --info -v '$work/ss64.exr' | grep -q 'specular samples 64' && oiiotool --info -v '$work/ss0.exr' | grep -q 'specular samples 0'"
check specular_samples_range expect_exit 2 "env-specular-samples" "$hdgltf" render --env-specular-samples 5000 -o "$work/x.png"
check exr_metadata bash -c "'$hdgltf' render '$work/spheres.glb' --env '$work/env.exr' -o '$work/meta.exr' --aov color,depth --width 16 --height 16 -q && info=\$(oiiotool --info -v '$work/meta.exr') && echo \"\$info\" | grep -q 'hdgltf:environment' && echo \"\$info\" | grep -q 'hdgltf:camera' && echo \"\$info\" | grep -q 'hdgltf:quality'"
check texture_levels bash -c "'$scenegen' materials '$work/levels.glb' >/dev/null && out=\$('$hdgltf' render '$work/levels.glb' -o '$work/levels.png' --width 64 --height 64) && '$hdgltf' render '$work/levels.glb' -o '$work/levels_all.png' --width 64 --height 64 --all-texture-levels -q && cmp '$work/levels.png' '$work/levels_all.png' && echo \"\$out\" | grep -Eq '[1-9][0-9]* finer mip levels not needed'"

# The launcher (bin/hdgltf) runs bin/hdgltf-core with glibc's huge-page malloc tunable,
# keeping the user's tunables; a stand-in core script shows what it receives.
mkdir -p "$work/launch" && cp "$hdgltf" "$work/launch/hdgltf"
printf '#!/bin/sh\necho "$GLIBC_TUNABLES|$*"\n' > "$work/launch/hdgltf-core" && chmod +x "$work/launch/hdgltf-core"
check launcher_sets_tunable bash -c "[ \"\$(env -u GLIBC_TUNABLES '$work/launch/hdgltf' render -o x.png)\" = 'glibc.malloc.hugetlb=1|render -o x.png' ]"
check launcher_appends_tunable bash -c "[ \"\$(GLIBC_TUNABLES=glibc.malloc.arena_max=2 '$work/launch/hdgltf')\" = 'glibc.malloc.arena_max=2:glibc.malloc.hugetlb=1|' ]"
check launcher_keeps_user_choice bash -c "[ \"\$(GLIBC_TUNABLES=glibc.malloc.hugetlb=0 '$work/launch/hdgltf')\" = 'glibc.malloc.hugetlb=0|' ]"
check launcher_opt_out bash -c "[ \"\$(env -u GLIBC_TUNABLES HDGLTF_HUGEPAGES=0 '$work/launch/hdgltf')\" = '|' ]"
rm "$work/launch/hdgltf-core"
check launcher_missing_core expect_exit 1 "cannot run" "$work/launch/hdgltf" --version
check launcher_same_image bash -c "'$hdgltf' render -o '$work/thp.png' --width 48 --height 32 -q && HDGLTF_HUGEPAGES=0 '$hdgltf' render -o '$work/nothp.png' --width 48 --height 32 -q && cmp '$work/thp.png' '$work/nothp.png'"

# 7. Plugins are found only through plugInfo.json: a copy of the core library elsewhere
#    (LD_LIBRARY_PATH wins over the build RPATH) has no install-location plugins.
mkdir -p "$work/isolated/lib"
cp "$libschema" "$work/isolated/lib/"
for f in "$(dirname "$libschema")"/libhdgltf_schema.so*; do cp -P "$f" "$work/isolated/lib/" 2>/dev/null; done
isolated() { env -u HDGLTF_PLUGINPATH LD_LIBRARY_PATH="$work/isolated/lib" "$@"; }
check no_plugins expect_exit 1 "no scene delegate plugin for '.glb'" isolated "$hdgltf" render -o "$work/x.png"
check pluginpath_finds_them bash -c "HDGLTF_PLUGINPATH='$plugindir' LD_LIBRARY_PATH='$work/isolated/lib' '$hdgltf' render -o '$work/p.png' --width 32 --height 32 -q"
cp -r "$plugindir" "$work/plugins_copy"
rm "$work/plugins_copy/hdGl/plugInfo.json"
check removed_manifest expect_exit 1 "no render delegate plugin" env HDGLTF_PLUGINPATH="$work/plugins_copy" LD_LIBRARY_PATH="$work/isolated/lib" "$hdgltf" render -o "$work/x.png"
printf '{"Plugins": [' > "$work/plugins_copy/hdGl/plugInfo.json"
check broken_manifest expect_exit 1 "hdGl/plugInfo.json: manifest is not valid JSON" env HDGLTF_PLUGINPATH="$work/plugins_copy" LD_LIBRARY_PATH="$work/isolated/lib" "$hdgltf" render -o "$work/x.png"
rm "$work/plugins_copy/hdGl/hdGl.so"
cp "$plugindir/hdGl/plugInfo.json" "$work/plugins_copy/hdGl/plugInfo.json"
check missing_library expect_exit 1 "hdGl.so' does not exist" env HDGLTF_PLUGINPATH="$work/plugins_copy" LD_LIBRARY_PATH="$work/isolated/lib" "$hdgltf" render -o "$work/x.png"

# Deep hierarchies: a chain of 10^5 nested nodes through every subcommand (no recursion
# bounded by the asset; the USDA stays linear in size).
"$scenegen" chain 100000 "$work/chain.gltf" >/dev/null
check deep_info bash -c "'$hdgltf' info '$work/chain.gltf' | grep -q '100000'"
check deep_validate "$hdgltf" validate "$work/chain.gltf"
check deep_render "$hdgltf" render "$work/chain.gltf" -o "$work/chain.png" --width 64 --height 64 -q
check deep_render_png png_ok "$work/chain.png"
check deep_convert bash -c "'$hdgltf' convert '$work/chain.gltf' '$work/chain.usda' 2>/dev/null && [ \$(grep -c 'def Xform \"n' '$work/chain.usda') -eq 100000 ]"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
