#!/usr/bin/env bash
# Sets up a fresh machine, builds omniloc and runs the main job on built-in defaults: the
# thesis's experiments in simulation, written to ./omniloc-report (or the folder given).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --build  # the main job needs no browser or clang
cmake --preset release -DOMNILOC_BUILD_TESTS=OFF -DOMNILOC_BUILD_BENCHMARKS=OFF -DOMNILOC_UNITY_BUILD=ON
cmake --build --preset release --target omniloc
# The Python module too (python/, docs/python.md), when the set-up found pybind11.
if cmake --build --preset release --target help | grep -q omniloc_python; then
  cmake --build --preset release --target omniloc_python
fi
build/release/omniloc report --out "${1:-omniloc-report}"
