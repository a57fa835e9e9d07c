#!/usr/bin/env bash
# strideplan benchmarks, one command: builds the C++ bench in Release, runs the plan() latency
# bench with its budgets, the instruction counts and the Python benches (binding overhead, numpy
# reference, direct SDFE, tabulation, force maps), then writes bench/RESULTS.md with the figures,
# the machine and the commands (beside the figures of the RESULTS.md it replaces), and the
# README's performance table (RESULTS.md's headline section).
#
#   bench/run.sh            full run (~5 min on 2 cores), writes bench/RESULTS.md
#   bench/run.sh --quick    short run (< 3 min): few iterations, time budgets x4 slack; writes
#                           build/bench/RESULTS.quick.md
#   --report-times          wall-time budgets and ratios are measured and reported (the report's
#                           "missed, reported" line), not failed: what CI gates on a shared host
#                           (.ci/run); instruction counts and agreement checks still fail the run
#
# Environment: PYTHON (default python3, as .ci/run) must import strideplan (pip install -e .)
# and have pin + pytest-benchmark (the `bench` extra); Eigen and Pinocchio's C++ headers come from
# its site-packages/cmeel.prefix. BENCH_BUILD (default build/bench). Budgets: see bench/README.md.
# Exit status: 0 when every budget and goal holds, 1 otherwise (every step still runs; with
# --report-times a missed wall-time budget does not count). The goals (bench/README.md) are the
# defaults; a caller may pass regression guards instead (STRIDEPLAN_BENCH_INSTR_BUDGET,
# instructions per plan(), default 3800, the goal; .ci/run passes a guard; STRIDEPLAN_BENCH_TAB_RATIO, tabulation
# vs the Pinocchio loop, default 20). STRIDEPLAN_BENCH_FOOTPRINT: the figures tests/cross/run.sh
# keeps (OUT/footprint.txt), for RESULTS.md's Cortex-M7 section.
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
QUICK=0
for a in "$@"; do
  case "$a" in
    --quick) QUICK=1 ;;
    --report-times) export STRIDEPLAN_BENCH_TIMES=report ;;
    -h|--help) sed -n '2,21p' "$0"; exit 0 ;;
    *) echo "unknown option $a" >&2; exit 2 ;;
  esac
done
[ "${STRIDEPLAN_BENCH_QUICK:-0}" != 0 ] && QUICK=1
PY=${PYTHON:-python3}
PY=$(command -v "$PY" || echo "$PY")  # absolute: its folder also holds cmake and ninja in a venv
BUILD=${BENCH_BUILD:-build/bench}
mkdir -p "$BUILD"
BUILD=$(cd "$BUILD" && pwd)
LOG=$BUILD/commands.log
: >"$LOG"
# Results of this run only (report.py reads whatever is there).
rm -f "$BUILD"/{bench_plan,callgrind,pytest_bench,python_summary}.json "$BUILD"/{failed,time_misses}.txt
FAILED=()
run() {  # run and log a command; remember failures, carry on
  echo "+ $*" | tee -a "$LOG"
  "$@"
  local rc=$?
  [ $rc -eq 0 ] || { FAILED+=("$* (exit $rc)"); echo "  -> exit $rc" | tee -a "$LOG"; }
  return 0
}
run_times() {  # run a command whose exit 1 means "a wall-time budget missed" (--report-times)
  echo "+ $*" | tee -a "$LOG"
  "$@"
  local rc=$?
  if [ $rc -eq 1 ] && [ "${STRIDEPLAN_BENCH_TIMES:-}" = report ]; then
    echo "$* (exit 1: a wall-time budget missed)" >>"$BUILD/time_misses.txt"
    echo "  -> exit 1: a wall-time budget missed (reported, not failed: --report-times)" | tee -a "$LOG"
  elif [ $rc -ne 0 ]; then
    FAILED+=("$* (exit $rc)")
    echo "  -> exit $rc" | tee -a "$LOG"
  fi
  return 0
}

if ! "$PY" -c "import strideplan, pinocchio, pytest_benchmark" 2>/dev/null; then
  echo "$PY cannot import strideplan, pinocchio and pytest_benchmark: pip install -e '.[bench]'" >&2
  exit 2
fi
CMEEL=$("$PY" -c "import sys,os;print(next(os.path.join(p,'cmeel.prefix') for p in sys.path if os.path.isdir(os.path.join(p,'cmeel.prefix'))))")
BIN_DIR=$(dirname "$PY")
CMAKE=$([ -f "$BIN_DIR/cmake" ] && [ -x "$BIN_DIR/cmake" ] && echo "$BIN_DIR/cmake" || command -v cmake)
GEN=()
{ [ -f "$BIN_DIR/ninja" ] || command -v ninja >/dev/null; } && GEN=(-G Ninja)
export PATH=$BIN_DIR:$PATH

if [ $QUICK = 1 ]; then
  ITERS=20000; WARMUP=2000; PIN_ITERS=20; SLACK=4; CALLS=100
  PYTEST_OPTS=(--benchmark-max-time=0.1 --benchmark-min-rounds=3)
  export STRIDEPLAN_BENCH_QUICK=1 STRIDEPLAN_BENCH_SLACK=$SLACK
else
  ITERS=200000; WARMUP=20000; PIN_ITERS=200; SLACK=1; CALLS=1000
  PYTEST_OPTS=()
  export STRIDEPLAN_BENCH_QUICK=0 STRIDEPLAN_BENCH_SLACK=1
fi
export STRIDEPLAN_BENCH_BUILD=$BUILD

echo "== build (Release) =="
run "$CMAKE" -S . -B "$BUILD" "${GEN[@]}" -DCMAKE_BUILD_TYPE=Release -DSTRIDEPLAN_BUILD_BENCH=ON \
  -DSTRIDEPLAN_BUILD_TESTS=OFF -DSTRIDEPLAN_BUILD_EXAMPLES=OFF -DSTRIDEPLAN_INSTALL=OFF \
  -DCMAKE_PREFIX_PATH="$CMEEL"
run "$CMAKE" --build "$BUILD" -j 2
BENCH=$BUILD/bench/cpp/strideplan_bench_plan
[ -x "$BENCH" ] || { echo "build failed" >&2; exit 1; }

echo "== cases (tables and stride demands) =="
run "$PY" bench/python/benchlib.py "$BUILD/cases.txt"

echo "== C++ plan() latency, budgets and Pinocchio baselines =="
# (exit 1: a time budget or the Pinocchio ratio missed; exit 2: bad input or the results disagree)
# Budgets (thesis case P = 50, s = 20): median <= 0.5 us, p99 <= 2 us, early exit, and the same
# with the 48 V supply limit on (thesis_supply, on the version-2 front table); the others
# are regression guards at about 2x the figures of bench/README.md on the reference machine.
run_times "$BENCH" --cases "$BUILD/cases.txt" --iters $ITERS --warmup $WARMUP --pin-iters $PIN_ITERS \
  --slack $SLACK --min-ratio-pinocchio 500 \
  --budget-median-us thesis=0.5 --budget-p99-us thesis=2.0 \
  --budget-median-us thesis_supply=0.5 --budget-p99-us thesis_supply=2.0 \
  --budget-median-us thesis_full=5 --budget-p99-us thesis_full=10 \
  --budget-median-us thesis_blend=2 --budget-p99-us thesis_blend=4 \
  --budget-median-us large=5 --budget-p99-us large=10 \
  --budget-median-us large_full=30 --budget-p99-us large_full=60 \
  --budget-median-us thesis_constraints=0.3 --budget-p99-us thesis_constraints=2 \
  --json "$BUILD/bench_plan.json"

echo "== instructions per plan() (callgrind) and table bytes per plan (lackey) =="
if command -v valgrind >/dev/null; then
  run bench/cpp/callgrind_plan.sh --build "$BUILD" --calls $CALLS \
    --budget-instructions "${STRIDEPLAN_BENCH_INSTR_BUDGET:-3800}" \
    --json "$BUILD/callgrind.json"
else
  # The instruction counts are a gate: without valgrind the run fails rather than skip them.
  FAILED+=("instructions per plan(): valgrind is not installed (apt-get install valgrind)")
  echo "valgrind not installed: instructions per plan() not counted (a failure)" | tee -a "$LOG"
fi

echo "== Python benches (pytest-benchmark) =="
rm -f "$BUILD/python_summary.json"
STRIDEPLAN_BENCH_CPP_JSON=$BUILD/bench_plan.json run "$PY" -m pytest bench/python -p no:cacheprovider \
  -q -rA --benchmark-json="$BUILD/pytest_bench.json" --benchmark-columns=min,median,mean,max,rounds \
  "${PYTEST_OPTS[@]}"

echo "== report =="
OUT=bench/RESULTS.md
[ $QUICK = 1 ] && OUT=$BUILD/RESULTS.quick.md
printf '%s\n' "${FAILED[@]:-}" >"$BUILD/failed.txt"
# The Cortex-M7 section: from tests/cross/run.sh's figures when STRIDEPLAN_BENCH_FOOTPRINT names
# them (OUT/footprint.txt), else the section of the RESULTS.md replaced is kept.
FOOT=()
[ -n "${STRIDEPLAN_BENCH_FOOTPRINT:-}" ] && FOOT=(--footprint "$STRIDEPLAN_BENCH_FOOTPRINT")
if [ $QUICK = 1 ]; then
  "$PY" bench/python/report.py --build "$BUILD" --out "$OUT" --quick 1 "${FOOT[@]}"
else  # a full run's headline is the README's performance table
  "$PY" bench/python/report.py --build "$BUILD" --out "$OUT" --quick 0 --readme README.md "${FOOT[@]}"
fi
echo "wrote $OUT"
if [ ${#FAILED[@]} -gt 0 ]; then
  echo "FAILED steps (a budget or goal missed, or an error):"
  printf '  %s\n' "${FAILED[@]}"
  exit 1
fi
echo "all budgets and goals met"
