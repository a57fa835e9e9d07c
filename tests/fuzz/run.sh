#!/usr/bin/env bash
# Fuzz campaign over the libFuzzer targets of tests/fuzz (tests/fuzz/README.md).
#
#   tests/fuzz/run.sh [--time SECONDS | --runs N] [--seed S] [--parallel J] [--build DIR]
#                     [--work DIR] [TARGET ...]
#
# Builds the targets with Clang (CXX, default clang++; STRIDEPLAN_FUZZ=ON: the core and the
# offline library instrumented, ASan/UBSan, asserts on) into --build (default build/fuzz), then
# runs each TARGET (default: all four) for SECONDS (default 60) or N executions, J at a time
# (default 1: one after the other); --seed fixes libFuzzer's random seed (default: a new one per
# run), so that --runs N with a seed replays the same inputs every time. Each target's corpus
# lives in WORK/corpus/TARGET (default WORK build/fuzz-work), seeded from the committed corpus and
# regression inputs and kept between runs, so a long campaign can be resumed; crashes go to
# WORK/artifacts/TARGET/, the log to WORK/TARGET.log. Prints one line per target (executions,
# exec/s, coverage, corpus, crashes); exits 1 if any target found a crash.
# CMAKE_PREFIX_PATH must let CMake find Eigen (e.g. the cmeel-eigen wheel's prefix).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
BUDGET=(-max_total_time=60)
BUILD=$ROOT/build/fuzz
WORK=$ROOT/build/fuzz-work
PARALLEL=1
SEED=()
TARGETS=()
while [ $# -gt 0 ]; do
  case $1 in
    --time) BUDGET=(-max_total_time="$2"); shift 2 ;;
    --runs) BUDGET=(-runs="$2"); shift 2 ;;
    --seed) SEED=(-seed="$2"); shift 2 ;;
    --build) BUILD=$2; shift 2 ;;
    --work) WORK=$2; shift 2 ;;
    --parallel) PARALLEL=$2; shift 2 ;;
    -h | --help) sed -n '2,16p' "$0"; exit 0 ;;
    -*) echo "run.sh: unknown option $1" >&2; exit 2 ;;
    *) TARGETS+=("$1"); shift ;;
  esac
done
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=(fuzz_table fuzz_table_resealed fuzz_forcemap fuzz_thermal)

# Debug with -O1: STRIDEPLAN_ASSERT stays on (a broken invariant inside the core is a finding).
cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_CXX_COMPILER="${CXX:-clang++}" \
  -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" -DSTRIDEPLAN_FUZZ=ON \
  -DSTRIDEPLAN_BUILD_TESTS=OFF -DSTRIDEPLAN_BUILD_EXAMPLES=OFF -DSTRIDEPLAN_INSTALL=OFF \
  -DSTRIDEPLAN_WERROR=ON >/dev/null
cmake --build "$BUILD" -j "${JOBS:-2}" --target "${TARGETS[@]/#/strideplan_}"

folder_of() {
  case $1 in
    fuzz_table | fuzz_table_resealed) echo table ;;
    fuzz_forcemap) echo forcemap ;;
    fuzz_thermal) echo thermal ;;
    *) echo "run.sh: unknown target $1" >&2; exit 2 ;;
  esac
}

# One target: run it, then write its summary line to WORK/TARGET.summary (and the first lines of
# what it found to WORK/TARGET.found).
run_one() {
  local t=$1 corpus=$WORK/corpus/$1 art=$WORK/artifacts/$1 log=$WORK/$1.log rc=0
  mkdir -p "$corpus" "$art"
  local seeds=("$HERE/corpus/$(folder_of "$t")")
  [ -d "$HERE/regressions/$t" ] && seeds+=("$HERE/regressions/$t")
  for d in "${seeds[@]}"; do cp -n "$d"/* "$corpus/"; done
  touch "$WORK/.start-$t" # crashes of this run: the artifacts newer than this
  # -max_len: room for the seed tables (<= 4.6 KB) to grow a row or a demand.
  "$BUILD/tests/fuzz/strideplan_$t" "${BUDGET[@]}" "${SEED[@]}" -max_len=8192 -timeout=20 \
    -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$art/" "$corpus" >"$log" 2>&1 \
    || rc=$?
  local runs speed last cov ft n kib crashes
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  n=$(find "$corpus" -type f | wc -l)
  kib=$(du -sk "$corpus" | cut -f1)
  crashes=$(find "$art" -type f -newer "$WORK/.start-$t" | wc -l)
  [ "$rc" = 0 ] || [ "$crashes" != 0 ] || crashes="rc=$rc"
  printf '%-22s %12s %9s %7s %7s %8s %8s %s\n' "$t" "${runs:-?}" "${speed:-?}" "${cov:-?}" \
    "${ft:-?}" "$n" "$kib" "$crashes" >"$WORK/$t.summary"
  grep -E 'invariant broken|runtime error|assertion failed|ERROR: AddressSanitizer|Test unit written' \
    "$log" | head -5 >"$WORK/$t.found" || true
}

mkdir -p "$WORK"
running=0
for t in "${TARGETS[@]}"; do
  folder_of "$t" >/dev/null
  run_one "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$PARALLEL" ]; then
    wait -n || true
    running=$((running - 1))
  fi
done
wait
failed=0
printf '%-22s %12s %9s %7s %7s %8s %8s %s\n' target executions exec/s cov ft corpus KiB crashes
for t in "${TARGETS[@]}"; do
  cat "$WORK/$t.summary"
  if [ -s "$WORK/$t.found" ] || ! grep -q ' 0$' "$WORK/$t.summary"; then
    failed=1
    cat "$WORK/$t.found" >&2
  fi
done
exit $failed
