#!/usr/bin/env bash
# Sets up a fresh machine (Debian packages), builds the release preset and runs the test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --build
# The tools only tests run (chromium, clang: most of the download) install while the code
# compiles, where that needs no password: a background sudo could not ask for one.
tools=""
tools_log="$(mktemp)"
if [[ $(id -u) -eq 0 ]] || sudo -n true 2> /dev/null; then
  bash scripts/setup.sh --tools > "$tools_log" 2>&1 &
  tools=$!
else
  bash scripts/setup.sh --tools
fi
# A unity build (OMNILOC_UNITY_BUILD): from scratch, 1.6x faster. demo.sh turns the tests and
# benchmarks off in the same build dir.
cmake --preset release -DOMNILOC_BUILD_TESTS=ON -DOMNILOC_BUILD_BENCHMARKS=ON \
  -DOMNILOC_UNITY_BUILD=ON
cmake --build --preset release
if [[ -n $tools ]] && ! wait "$tools"; then
  cat "$tools_log" >&2
  echo "test.sh: installing the test tools (scripts/setup.sh --tools) failed" >&2
  exit 1
fi
rm -f "$tools_log"
echo "test.sh: set up and built in $SECONDS s"  # .ci/run starts the fuzz build on this line
ctest --preset release -j2
