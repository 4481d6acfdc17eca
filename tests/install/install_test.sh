#!/usr/bin/env bash
# Installs hdgltf into a temporary prefix, builds a consumer project with find_package(hdgltf)
# and runs it against the installed files. Usage: install_test.sh BUILD_DIR SOURCE_DIR WORK [CXXFLAGS]
set -eu
build=$1 src=$2 work=$3 cxxflags=${4:-}
rm -rf "$work"; mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
unset HDGLTF_PLUGINPATH HDGLTF_NODEDEFS
cmake -S "$src/tests/install/consumer" -B "$work/consumer" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_CXX_FLAGS="$cxxflags" -DCMAKE_EXE_LINKER_FLAGS="$cxxflags" > "$work/configure.log"
cmake --build "$work/consumer" > "$work/build.log"
"$work/consumer/consumer"
# The installed CLI finds its plugins beside the installed core library.
"$work/prefix/bin/hdgltf" render -o "$work/demo.png" --width 64 --height 36 -q
test -s "$work/demo.png"
# The plugin host example from docs/ builds against the install and renders through the
# registry: first from the install location, then only through $HDGLTF_PLUGINPATH.
cmake -S "$src/docs/examples/pluginHost" -B "$work/host" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_CXX_FLAGS="$cxxflags" -DCMAKE_EXE_LINKER_FLAGS="$cxxflags" > "$work/host-configure.log"
cmake --build "$work/host" > "$work/host-build.log"
"$build/bin/hdgltf_scenegen" quad "$work/quad.glb"
"$work/host/plugin_host" "$work/quad.glb" "$work/quad.ppm"
test "$(head -c 2 "$work/quad.ppm")" = "P6"
# The installed Python module (when built) finds the installed core library and plugins.
# (Skipped for sanitizer builds: python.docExamples covers the module there.)
if [ -d "$work/prefix/lib/python3/dist-packages" ] && [ -z "$cxxflags" ]; then
  PYTHONPATH="$work/prefix/lib/python3/dist-packages" /usr/bin/python3 -c "
import hdgltf, sys
s = hdgltf.Scene(sys.argv[1])
img = s.render(32, 32)
assert img.shape == (32, 32, 4) and img[..., :3].max() > 0.05
" "$work/quad.glb"
fi
mv "$work/prefix/lib/hdgltf/plugins" "$work/moved_plugins"
if "$work/host/plugin_host" "$work/quad.glb" "$work/none.ppm" 2> "$work/none.log"; then echo "found plugins without manifests"; exit 1; fi
grep -q "no scene delegate plugin" "$work/none.log"
HDGLTF_PLUGINPATH="$work/moved_plugins" "$work/host/plugin_host" "$work/quad.glb" "$work/quad2.ppm"
cmp "$work/quad.ppm" "$work/quad2.ppm"
echo "install: 2 passed, 0 failed"
