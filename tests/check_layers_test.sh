#!/usr/bin/env bash
# The layer check passes on the tree and fails on a copy whose core includes the simulator.
set -euo pipefail
source_dir=${1:?usage: check_layers_test.sh SOURCE_DIR}
bash "$source_dir/scripts/check_layers.sh" "$source_dir"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/include/omniloc/filters" "$work/src"
printf '#include "omniloc/sim/simulator.hpp"\n' > "$work/include/omniloc/filters/bad.hpp"
if bash "$source_dir/scripts/check_layers.sh" "$work" 2> "$work/err"; then
  echo "a core header that includes the simulator was not caught" >&2
  exit 1
fi
grep -q "filters/bad.hpp: includes omniloc/sim/" "$work/err"
echo "layer rule checked"
