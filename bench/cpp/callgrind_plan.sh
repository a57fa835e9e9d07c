#!/usr/bin/env bash
# Instructions per Planner::plan() call (valgrind --tool=callgrind) and bytes of table one plan
# loads (valgrind --tool=lackey), for the cases of bench/run.sh. Repeatable on a noisy machine:
# instruction counts do not depend on load or clock.
#
#   bench/cpp/callgrind_plan.sh [--build DIR] [--cases FILE] [--calls N] [--budget-instructions N]
#                               [--json PATH]
#
# Instructions per call, two ways that must agree to ~1%:
#   diff:   (total of N calls - total of 0 calls) / N  (whole program, demands cycled as in the
#           timing loop; includes the loop's own few instructions)
#   toggle: --toggle-collect on the non-inlined wrapper call_plan(), divided by N
# Bytes of table one plan loads: one traced call (lackey --trace-mem), distinct bytes loaded from
# the table's storage (cell coefficients and the planner layout) between two stores to a marker
# word around the call; "computed" is the layout's own figure: positions x arrays read x 8 bytes (12 arrays on
# a height row: Tinv, C, Cxx, Z, Zxx; 24 between rows: both rows' Tinv, F_za, Z and their Pxx).
# Exit status 1 if the thesis case (early exit) is above --budget-instructions (default 3800).
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD=build/bench
CASES=
CALLS=1000
BUDGET=3800
JSON=
while [ $# -gt 0 ]; do
  case "$1" in
    --build) BUILD=$2; shift 2 ;;
    --cases) CASES=$2; shift 2 ;;
    --calls) CALLS=$2; shift 2 ;;
    --budget-instructions) BUDGET=$2; shift 2 ;;
    --json) JSON=$2; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
CASES=${CASES:-$BUILD/cases.txt}
BIN=$BUILD/bench/cpp/strideplan_bench_plan
command -v valgrind >/dev/null || { echo "valgrind not found (apt-get install valgrind)" >&2; exit 2; }
[ -x "$BIN" ] || { echo "$BIN missing: run bench/run.sh (or build with -DSTRIDEPLAN_BUILD_BENCH=ON)" >&2; exit 2; }
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

total() {  # total Ir of a callgrind run
  valgrind --tool=callgrind --callgrind-out-file="$TMP/cg.out" "$@" 2>&1 >/dev/null \
    | sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}

rows=()
# thesis_load: the thesis case under the front leg's rated load along the leg (the cost of a load
# limit: the leg axes of the call and the load row in the test; the demands never reach it).
for spec in thesis: thesis:--full thesis_blend: thesis_supply: thesis:--load large: large:--full \
  thesis:--constraints thesis_blend:--constraints; do
  name=${spec%%:*}
  flag=${spec#*:}
  label=$name${flag:+_${flag#--}}
  zero=$(total "$BIN" --cases "$CASES" --count-calls 0 --case "$name" $flag)
  many=$(total "$BIN" --cases "$CASES" --count-calls "$CALLS" --case "$name" $flag)
  tog=$(valgrind --tool=callgrind --toggle-collect='*call_plan*' --callgrind-out-file="$TMP/tg.out" \
        "$BIN" --cases "$CASES" --count-calls "$CALLS" --case "$name" $flag 2>&1 >/dev/null \
        | sed -n 's/.*Collected : \([0-9]*\).*/\1/p')
  # One traced call: table bytes loaded.
  valgrind --tool=lackey --trace-mem=yes --log-file="$TMP/lk.txt" \
    "$BIN" --cases "$CASES" --count-calls 1 --case "$name" $flag --trace-table >"$TMP/lk.out"
  bytes=$(python3 - "$TMP/lk.txt" "$TMP/lk.out" <<'EOF'
import sys
trace, out = sys.argv[1], sys.argv[2]
ranges, marker, pos, heights = {}, None, 0, 0
for line in open(out):
    f = line.split()
    if line.startswith("TRACE marker"):
        marker = int(f[2], 16)
    elif line.startswith("TRACE range"):
        ranges[f[2]] = (int(f[3], 16), int(f[4], 16))
    elif line.startswith("TRACE positions"):
        pos = int(f[2])
started = False
words = {k: set() for k in ranges}
lines = {k: set() for k in ranges}
for line in open(trace):
    kind = line[:2]
    if kind not in (" L", " M", " S"):
        continue
    addr, size = line[3:].split(",")
    a, n = int(addr, 16), int(size)
    if a == marker and kind == " S":  # start marker, then (second store) end marker
        if started:
            break
        started = True
        continue
    if not started or kind == " S":
        continue
    for k, (lo, hi) in ranges.items():
        if lo <= a < hi:
            words[k].update(range(a, a + n))
            lines[k].update(range(a // 64, (a + n - 1) // 64 + 1))
print(" ".join(f"{k}={len(words[k])}/{64 * len(lines[k])}" for k in sorted(ranges)), f"positions={pos}")
EOF
)
  rows+=("$label $zero $many $tog $bytes")
done

python3 - "$CALLS" "$BUDGET" "${JSON:-}" "${rows[@]}" <<'EOF'
import json, sys
calls, budget, path = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
res = []
for row in sys.argv[4:]:
    f = row.split()
    label, zero, many, tog = f[0], int(f[1]), int(f[2]), int(f[3])
    kv = dict(x.split("=") for x in f[4:])
    pos = int(kv["positions"])
    # 12 arrays on a height row, 24 between rows, 14 with the supply limit (the two rate rows)
    arrays = 24 if "blend" in label else (14 if "supply" in label else 12)
    cc_b, cc_l = map(int, kv["cell_coefficients"].split("/"))
    pl_b, pl_l = map(int, kv["planner_layout"].split("/"))
    res.append({
        "case": label,
        "instructions_per_call_diff": (many - zero) / calls,
        "instructions_per_call_toggle": tog / calls,
        "table_bytes_loaded": cc_b + pl_b,
        "table_cache_line_bytes": cc_l + pl_l,
        "planner_layout_bytes": pl_b,
        "cell_coefficient_bytes": cc_b,
        "table_bytes_computed": pos * arrays * 8,
        "positions": pos,
    })
print(f"{'case':<14} {'instr/call (diff)':>18} {'(toggle)':>10} {'table bytes loaded':>19} "
      f"{'in 64B lines':>13} {'computed':>9}")
for r in res:
    print(f"{r['case']:<14} {r['instructions_per_call_diff']:>18.0f} "
          f"{r['instructions_per_call_toggle']:>10.0f} {r['table_bytes_loaded']:>19} "
          f"{r['table_cache_line_bytes']:>13} {r['table_bytes_computed']:>9}")
thesis = next(r for r in res if r["case"] == "thesis")
ok = thesis["instructions_per_call_toggle"] <= budget
print(f"{'PASS' if ok else 'FAIL'} thesis instructions per plan() "
      f"{thesis['instructions_per_call_toggle']:.0f} <= {budget}")
if path:
    with open(path, "w") as fh:
        json.dump({"calls": calls, "budget_instructions": budget, "pass": ok, "cases": res}, fh,
                  indent=2)
sys.exit(0 if ok else 1)
EOF
