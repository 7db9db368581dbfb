#!/usr/bin/env bash
# Reproduces docs/accuracy.md: imports the recorded data sets under ../shared/data (MRCLAM
# dataset 6, robots 1-5; UTIAS Lost in the Woods), estimates each with no config (causal, whole
# run, the pose found from the first landmark sightings) and scores it against the motion
# capture. Usage: scripts/accuracy.sh [BUILD_DIR] [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build/release}"
out="${2:-accuracy-runs}"
data="../shared/data"
omniloc="$build/omniloc"
mkdir -p "$out"
score() {  # RUN_DIR NAME
  "$omniloc" estimate "$1" --out "$1/estimate.csv" 2> "$1/estimate.log"
  printf '%s ' "$2"
  "$omniloc" evaluate "$1" "$1/estimate.csv" --json
}
for robot in 1 2 3 4 5; do
  run="$out/mrclam6_robot$robot"
  "$omniloc" import mrclam "$data/mrclam/MRCLAM_Dataset6" --robot "$robot" --out "$run" > /dev/null
  score "$run" "mrclam6_robot$robot"
done
"$omniloc" import litw "$data/utias-lost-in-the-woods" --out "$out/litw" > /dev/null
score "$out/litw" litw
