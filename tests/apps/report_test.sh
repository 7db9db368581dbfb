#!/usr/bin/env bash
# ctest's report checks (tests/CMakeLists.txt, docs/report.md):
#   report_test.sh page OMNILOC OUT_DIR [--expect-figures]
#       runs `omniloc report --quick` into OUT_DIR, then checks that every number on the page
#       is results.json's, every caption is there and every image is a real PNG;
#   report_test.sh browser OUT_DIR SCREENSHOT
#       opens that page in headless Chromium (every image loaded, none broken) and keeps a
#       screenshot; exit 77 (skipped) where Chromium cannot start.
set -euo pipefail
here="$(cd "$(dirname "$0")/../.." && pwd)"
python=/usr/bin/python3  # any python3 will do: check_report.py needs the standard library only
[[ -x "$python" ]] || python=python3
case "$1" in
  page)
    omniloc="$2"
    out="$3"
    shift 3
    mkdir -p "$(dirname "$out")"
    "$omniloc" report --quick --keep-runs none --out "$out" > "$out.log"
    exec "$python" "$here/scripts/check_report.py" "$out" "$@"
    ;;
  browser)
    exec "$python" "$here/scripts/check_report.py" "$2" --browser --screenshot "$3"
    ;;
esac
echo "usage: report_test.sh page OMNILOC OUT_DIR [--expect-figures] | browser OUT_DIR SCREENSHOT" >&2
exit 2
