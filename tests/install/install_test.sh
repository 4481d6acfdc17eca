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
echo "install: 1 passed, 0 failed"
