#!/usr/bin/env bash
# The light install: a fresh venv and `pip install WHEEL` with its dependencies resolved by pip,
# as a user gets them. It must bring numpy and nothing of the extras (no mujoco, osqp, scipy,
# matplotlib, dask, ...); `import strideplan` and the numpy-only verbs (plan, tabulate, envelope,
# export-c) work; a verb needing an extra exits 2 with one line naming it.
# Usage: tests/consumer/numpy_only.sh WHEEL [WORK_DIR]
set -euo pipefail
if [[ $# -lt 1 || ! -f "$1" ]]; then
  echo "usage: $0 WHEEL [WORK_DIR] (no wheel ${1:-given})" >&2
  exit 2
fi
wheel=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
if [[ $# -ge 2 && -n "$2" ]]; then
  mkdir -p "$2"
  work=$(cd "$2" && pwd)
else
  work=$(mktemp -d "${TMPDIR:-/tmp}/strideplan-light.XXXXXX")
  trap 'rm -rf "$work"' EXIT
fi
py=${PYTHON:-python3}

rm -rf "$work/venv"
"$py" -m venv "$work/venv"
vpy=$work/venv/bin/python
sp=$work/venv/bin/strideplan
"$vpy" -m pip install -q "$wheel"
cd "$work"
unset PYTHONPATH

echo "== installed:"
"$vpy" -m pip list --format=freeze | tee "$work/installed.txt"
extras="mujoco osqp scipy matplotlib tqdm dask distributed pyarrow bokeh threadpoolctl pin"
for name in $extras; do
  if grep -iq "^$name==" "$work/installed.txt"; then
    echo "FAIL: pip install of the wheel brought $name (an extra's dependency)" >&2
    exit 1
  fi
done
grep -iq "^numpy==" "$work/installed.txt"

echo "== numpy-only verbs"
"$sp" --version
"$sp" plan >plan.txt
grep -q "feasible" plan.txt
"$sp" tabulate --leg front --heights 0.45 --x=-0.2,0.2,9 --velocities 0,10 -o front.sptable >/dev/null
"$sp" plan --table front.sptable --height 0.45 >/dev/null || test $? -eq 1 # may be infeasible
"$sp" envelope --x=-0.1 --height 0.45 >/dev/null
"$sp" export-c front.sptable -o front.h >/dev/null
grep -q "front" front.h

echo "== a verb needing an extra: exit 2, one line naming it"
set +e
"$sp" validate >out.txt 2>err.txt
code=$?
set -e
cat err.txt
test "$code" -eq 2
test "$(wc -l <err.txt)" -eq 1
grep -q 'validate extra' err.txt
echo "light install OK"
