#!/usr/bin/env bash
# Installs the build tree BUILD_DIR into a temporary prefix, builds examples/consumer against it
# with find_package(omniloc CONFIG) and runs it; also checks the pkg-config file and the
# installed executable. Used by ctest (InstallAndConsume).
set -euo pipefail
build_dir=${1:?usage: test_install.sh BUILD_DIR}
source_dir=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build_dir" --prefix "$work/prefix" > "$work/install.log"
cmake -S "$source_dir/examples/consumer" -B "$work/consumer" -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/configure.log"
cmake --build "$work/consumer" > "$work/build.log"
"$work/consumer/consumer"
"$work/prefix/bin/omniloc" --help > /dev/null

pc=$(find "$work/prefix" -name omniloc.pc | head -1)
test -n "$pc"
if command -v pkg-config > /dev/null; then
  PKG_CONFIG_PATH=$(dirname "$pc") pkg-config --cflags --libs omniloc > /dev/null
fi

echo "installed to a prefix, found by find_package and pkg-config, consumer ran"
