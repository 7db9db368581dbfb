#!/usr/bin/env bash
# The layer rule, checked: a file of a layer includes omniloc headers of the layers below it
# only (docs/architecture.md). Run by the build (target check_layers) and by ctest; prints each
# offending include and exits 1.
set -euo pipefail
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
core="geometry platform kinematics odometry sensors camera filters estimator"
declare -A allowed=(
  [core]="$core"
  [sim]="$core sim"
  [eval]="$core eval"
  [calibration]="$core eval calibration"
  [io]="$core sim eval calibration io"
  [vision]="$core sim eval calibration io vision"
  [experiments]="$core sim eval calibration io vision experiments"
)
status=0
check() {  # check LAYER_DIR RULE
  local dir=$1 rule=$2 file inc
  for file in "$root/include/omniloc/$dir"/*.hpp "$root/src/$dir"/*.cpp "$root/src/$dir"/*.hpp; do
    [[ -e $file ]] || continue
    while IFS= read -r inc; do
      if [[ " ${allowed[$rule]} " != *" $inc "* ]]; then
        echo "${file#"$root"/}: includes omniloc/$inc/, above the $dir layer (${rule})" >&2
        status=1
      fi
    done < <(grep -o '#include "omniloc/[a-z_]*/' "$file" | sed 's|#include "omniloc/||; s|/$||' | sort -u)
  done
}
for layer in $core; do check "$layer" core; done
for layer in sim eval calibration io vision experiments; do check "$layer" "$layer"; done
exit $status
