#!/usr/bin/env bash
# Installs the Debian packages omniloc needs to build, test and benchmark.
# Idempotent; safe to run as root on a fresh Debian 12 machine.
#
#   bash scripts/setup.sh            # everything below
#   bash scripts/setup.sh --build    # what configuring and building need (CMake looks for
#                                    # pytest, numpy and matplotlib when it configures)
#   bash scripts/setup.sh --tools    # the tools only tests and scripts run: chromium and clang
#
# scripts/test.sh installs the tools while it compiles: they are most of the download.
set -euo pipefail
build_packages=(build-essential cmake ninja-build libeigen3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
                libgtest-dev libgmock-dev googletest libbenchmark-dev
                libopencv-core-dev libopencv-imgproc-dev libpng-dev
                python3-dev python3-pybind11 python3-numpy python3-pytest python3-matplotlib)
tool_packages=(clang libclang-rt-dev  # clang and its libFuzzer: scripts/fuzz.sh
               chromium)  # the report's browser test (ReportInBrowser, docs/report.md)
case "${1:-}" in
  "") packages=("${build_packages[@]}" "${tool_packages[@]}") ;;
  --build) packages=("${build_packages[@]}") ;;
  --tools) packages=("${tool_packages[@]}") ;;
  *) echo "setup.sh: unknown option $1 (--build, --tools or none)" >&2; exit 2 ;;
esac
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo_cmd=""
  [[ $(id -u) -ne 0 ]] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq "${missing[@]}"
fi
[[ "${1:-}" == --tools ]] && exit 0
# The Python bindings: make the build tree's package importable by python3 (docs/python.md).
bash "$(dirname "$0")/python-setup.sh" || echo "setup.sh: python-setup.sh failed: omniloc is importable only with PYTHONPATH=build/release/python" >&2
