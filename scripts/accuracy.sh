#!/usr/bin/env bash
# Reproduces every figure of docs/accuracy.md: imports the recorded data sets under
# ../shared/data (MRCLAM dataset 6, robots 1-5; UTIAS Lost in the Woods), estimates each with
# no config (causal, whole run, the pose found from the first landmark sightings), scores it
# against the motion capture, and draws the figures (with Debian's python3-matplotlib, when
# installed). Usage: scripts/accuracy.sh [BUILD_DIR] [OUT_DIR]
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
# The calibrations the importers' figures come from.
"$omniloc" calibrate twist "$out"/mrclam6_robot{1,2,3,4,5} --out "$out/mrclam6_twist.yaml" --json
"$omniloc" calibrate landmark-sensor "$out"/mrclam6_robot{1,2,3,4,5} --out "$out/mrclam6_camera.yaml" --json
"$omniloc" calibrate twist "$out/litw" --out "$out/litw_twist.yaml" --json
"$omniloc" calibrate landmark-sensor "$out/litw" --out "$out/litw_laser.yaml" --json
if /usr/bin/python3 -c "import matplotlib" 2> /dev/null; then
  /usr/bin/python3 scripts/plot_accuracy.py "$out/mrclam6_robot3" "MRCLAM 6, robot 3" "$out/accuracy_mrclam6_robot3.png"
  /usr/bin/python3 scripts/plot_accuracy.py "$out/litw" "Lost in the Woods" "$out/accuracy_litw.png"
else
  echo "python3-matplotlib is not installed: no figures (apt-get install python3-matplotlib)" >&2
fi
