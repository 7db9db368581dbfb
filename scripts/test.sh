#!/usr/bin/env bash
# Sets up a fresh machine (Debian packages), builds the release preset and runs the test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release -DOMNILOC_BUILD_TESTS=ON -DOMNILOC_BUILD_BENCHMARKS=ON  # demo.sh turns them off in the same build dir
cmake --build --preset release
ctest --preset release -j2
