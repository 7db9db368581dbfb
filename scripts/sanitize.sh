#!/usr/bin/env bash
# The sanitizer job (docs/reliability.md): the whole C++ test suite built with clang, ASan and
# UBSan (-O1, every UBSan finding fatal), in the fuzz preset's build folder so that the fuzz
# targets (scripts/fuzz.sh --no-build) come from the same build. The Python tests are not in
# it (an ASan-built extension cannot be loaded into a plain python3); scripts/test.sh runs them.
#
#   bash scripts/sanitize.sh            # configure, build, ctest
set -euo pipefail
cd "$(dirname "$0")/.."
# The fuzz preset with the tests on: -fsanitize=fuzzer-no-link only adds coverage callbacks,
# which the ASan runtime answers when no fuzzer is linked.
# The fuzz targets first (fuzz.sh also readies a folder make configured before), then the tests.
bash scripts/fuzz.sh --build-only
cmake --preset fuzz -DOMNILOC_BUILD_TESTS=ON > /dev/null
cmake --build build/fuzz -j2
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
# InstallAndConsume builds a plain consumer against the installed libraries: not with these
# (instrumented) ones.
ctest --test-dir build/fuzz -j2 --output-on-failure -E InstallAndConsume
