#!/usr/bin/env bash
# Builds the readers' libFuzzer targets (the fuzz preset: clang, ASan, UBSan) and runs each for
# --seconds N (default 30) from its seed corpus, fuzz/corpus/TARGET (docs/reliability.md,
# "Fuzzing"). Exits non-zero on any finding, naming the file that holds the input.
#
#   bash scripts/fuzz.sh                      # every target, 30 s each (what CI runs)
#   bash scripts/fuzz.sh --seconds 600 gyro_csv run_yaml
#   bash scripts/fuzz.sh --no-build --seconds 5
#   bash scripts/fuzz.sh --build-only       # build, run nothing (.ci/run, beside the suite)
#   bash scripts/fuzz.sh --jobs 2           # two targets at a time (one core each)
#
# New inputs go to build/fuzz/corpus/TARGET (the repository's seeds are only read), findings to
# build/fuzz/artifacts/TARGET/, each run's output to build/fuzz/logs/TARGET.log. Reproduce a
# finding with build/fuzz/fuzz/TARGET_fuzz FILE.
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
build="$root/build/fuzz"
lock=/tmp/omniloc-build.lock
seconds=30
jobs=1
do_build=1
do_run=1
targets=()

usage() {
  sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'
  exit "$1"
}

while (($#)); do
  case "$1" in
    --seconds) seconds="${2:?--seconds needs a number}"; shift 2 ;;
    --jobs) jobs="${2:?--jobs needs a number}"; shift 2 ;;
    --no-build) do_build=0; shift ;;
    --build-only) do_run=0; shift ;;
    -h | --help) usage 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; usage 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done

# Every fuzz/NAME_fuzz.cpp is a target (fuzz/CMakeLists.txt lists the same).
all_targets() {
  for source in "$root"/fuzz/*_fuzz.cpp; do
    basename "$source" _fuzz.cpp
  done
}
((${#targets[@]})) || mapfile -t targets < <(all_targets)

# The largest input worth trying: a few times the seeds, small enough to run fast.
max_len() {
  case "$1" in
    *_import) echo 8192 ;;  # several files in one input
    *) echo 4096 ;;
  esac
}

# The fuzz preset builds with Ninja (its libraries then compile side by side, not one target
# after another: 25 % faster from scratch); a folder make configured before is configured
# afresh, its corpus and findings kept.
forget_make_configuration() {
  if grep -qs 'CMAKE_GENERATOR:INTERNAL=Unix Makefiles' "$build/CMakeCache.txt"; then
    rm -rf "$build/CMakeCache.txt" "$build/CMakeFiles"
  fi
}

build_fuzzers() {
  if ! command -v clang++ > /dev/null; then
    echo "fuzz.sh: clang++ not found; run scripts/setup.sh (clang, libclang-rt-dev)" >&2
    exit 2
  fi
  forget_make_configuration
  # The shared lock: one build at a time on this machine, whoever starts it.
  (cd "$root" && flock "$lock" bash -c 'cmake --preset fuzz > /dev/null && cmake --build --preset fuzz')
}

# Prints "TARGET: STATUS, N runs, cov C, ft F, corpus K" from a libFuzzer log.
summary() {
  local target="$1" log="$2" status="$3"
  local runs cov ft corp
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -oE 'cov: [0-9]+' "$log" | tail -1 | cut -d' ' -f2 || true)
  ft=$(grep -oE 'ft: [0-9]+' "$log" | tail -1 | cut -d' ' -f2 || true)
  corp=$(grep -oE 'corp: [0-9]+' "$log" | tail -1 | cut -d' ' -f2 || true)
  printf '%-22s %-8s runs %-10s cov %-6s ft %-6s corpus %s\n' "$target" "$status" "${runs:-?}" \
    "${cov:-?}" "${ft:-?}" "${corp:-?}"
}

run_target() {
  local target="$1"
  local binary="$build/fuzz/${target}_fuzz"
  local seeds="$root/fuzz/corpus/$target"
  local corpus="$build/corpus/$target"
  local artifacts="$build/artifacts/$target/"
  local log="$build/logs/$target.log"
  if [[ ! -x "$binary" ]]; then
    echo "fuzz.sh: no target $target (no $binary)" >&2
    return 2
  fi
  mkdir -p "$corpus" "$artifacts" "$(dirname "$log")"
  local dict=()
  [[ -f "$root/fuzz/dict/$target.dict" ]] && dict=(-dict="$root/fuzz/dict/$target.dict")
  # The first corpus folder takes the new inputs; the seeds are only read.
  # In a subshell whose stderr is dropped: a crash is in the log, not bash's "Aborted" line.
  local status=0
  (ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1}" \
    UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}" \
    nice -n 19 "$binary" -max_total_time="$seconds" -max_len="$(max_len "$target")" \
    -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$artifacts" \
    "${dict[@]}" "$corpus" "$seeds" > "$log" 2>&1; exit $?) 2> /dev/null || status=$?
  if ((status == 0)); then
    summary "$target" "$log" ok
    return 0
  fi
  summary "$target" "$log" FINDING
  grep -E '==omniloc-fuzz== FINDING|ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:' \
    "$log" | head -3 | sed 's/^/    /'
  grep -E 'Test unit written to' "$log" | sed 's/^/    /' || true
  echo "    log: $log"
  return 1
}

# Waits for one running target and prints its report.
declare -A target_of=()
failed=()
finish_one() {
  local pid status=0
  wait -n -p pid || status=$?
  local target="${target_of[$pid]}"
  unset "target_of[$pid]"
  cat "$build/logs/$target.report"
  ((status == 0)) || failed+=("$target")
}

if ((do_build)); then
  build_fuzzers
  echo "fuzz.sh: built in $SECONDS s"
fi
((do_run)) || exit 0
echo "fuzz.sh: ${#targets[@]} targets, ${seconds} s each, ${jobs} at a time"
mkdir -p "$build/logs"
for target in "${targets[@]}"; do
  ((${#target_of[@]} < jobs)) || finish_one
  run_target "$target" > "$build/logs/$target.report" 2>&1 &
  target_of[$!]="$target"
done
while ((${#target_of[@]})); do
  finish_one
done
if ((${#failed[@]})); then
  echo "fuzz.sh: FAILED: ${failed[*]} (reports above)" >&2
  exit 1
fi
echo "fuzz.sh: no findings"
