#!/usr/bin/env bash
# Consumer check of the C++ library from pip: a fresh venv, `pip install` of the built wheel, then
# cpp/examples/plan_stride.cpp and plan_embedded.cpp (tests/consumer/find_package) built with
# find_package(strideplan CONFIG) through `python -m strideplan --cmake-dir` and run on the table
# the wheel ships; the cmake.root entry point's prefix finds the same package; the wheel holds no
# offline headers and a controller no offline code; the README's C++ snippet builds and plans. Eigen is found by the package's config alone
# (the cmeel-eigen wheel on the venv's sys.path, or the system's).
# Usage: tests/consumer/wheel.sh WHEEL [WORK_DIR]
#   WHEEL     the strideplan wheel (pip wheel . --no-deps -w DIR)
#   WORK_DIR  venv and build directory (kept); default a temporary directory, removed at exit
# The venv takes the wheel's Python dependencies (numpy, ...) from the running Python's
# site-packages (${PYTHON:-python3}, a .pth file) instead of downloading them; its own strideplan,
# the wheel's, comes first.
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
if [[ $# -lt 1 || ! -f "$1" ]]; then
  echo "usage: $0 WHEEL [WORK_DIR] (no wheel ${1:-given})" >&2
  exit 2
fi
wheel=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
if [[ $# -ge 2 && -n "$2" ]]; then
  mkdir -p "$2"
  work=$(cd "$2" && pwd)
else
  work=$(mktemp -d "${TMPDIR:-/tmp}/strideplan-wheel.XXXXXX")
  trap 'rm -rf "$work"' EXIT
fi
jobs=${JOBS:-2}
py=${PYTHON:-python3}

echo "== fresh venv, pip install $(basename "$wheel")"
rm -rf "$work/venv"
"$py" -m venv "$work/venv"
vpy=$work/venv/bin/python
vsite=$("$vpy" -c "import sysconfig;print(sysconfig.get_paths()['purelib'])")
"$py" -c "import sysconfig;p=sysconfig.get_paths();print(p['purelib']);print(p['platlib'])" \
  | sort -u >"$vsite/_strideplan_deps.pth"
"$vpy" -m pip install -q --no-deps --no-index --ignore-installed "$wheel" # not the .pth's
# Nothing of this checkout on the path: the wheel's strideplan alone.
cd "$work"
unset PYTHONPATH CMAKE_PREFIX_PATH
test "$("$vpy" -c "import strideplan,os;print(os.path.dirname(strideplan.__file__))")" \
  = "$vsite/strideplan"

cmake_dir=$("$vpy" -m strideplan --cmake-dir)
include_dir=$("$vpy" -m strideplan --include-dir)
test "$("$work/venv/bin/strideplan" --cmake-dir)" = "$cmake_dir"
echo "cmake dir: $cmake_dir"
test -f "$cmake_dir/strideplanConfig.cmake"
test -f "$cmake_dir/strideplanConfigVersion.cmake"
test -f "$cmake_dir/StrideplanEmbed.cmake"
test -f "$include_dir/strideplan/strideplan.hpp"
test -f "$include_dir/strideplan/version.hpp"
test -f "$vsite/strideplan/lib/libstrideplan.a"
for header in stance.hpp chain_dynamics.hpp forcemap.hpp; do # offline headers are not shipped
  test ! -e "$include_dir/strideplan/$header"
done
table=$vsite/strideplan/tables/front_leg.sptable
test -f "$table"

echo "== find_package(strideplan CONFIG) with -DCMAKE_PREFIX_PATH=\$(python -m strideplan --cmake-dir)"
# As in the activated venv (VIRTUAL_ENV, PATH): the config asks its Python for cmeel.prefix.
VIRTUAL_ENV="$work/venv" PATH="$work/venv/bin:$PATH" cmake -S "$repo/tests/consumer/find_package" -B "$work/fp" \
  -DCMAKE_BUILD_TYPE=Release -DSTRIDEPLAN_TABLE="$table" -DCMAKE_PREFIX_PATH="$cmake_dir" \
  >"$work/fp-configure.log"
grep -E '^(strideplan|Eigen3)_DIR:' "$work/fp/CMakeCache.txt"
cmake --build "$work/fp" -j"$jobs" >"$work/fp-build.log"
"$work/fp/plan_stride" "$table"
"$work/fp/plan_embedded" "$table"

echo "== README \"C++ usage\": its snippet builds against the wheel and plans a feasible stride"
mkdir -p "$work/readme"
awk '/^## C\+\+ usage/{f=1} f&&/^```cpp/{c=1;next} c&&/^```/{exit} c' "$repo/README.md" >"$work/readme/snippet"
{
  grep '^#include' "$work/readme/snippet"
  echo 'int main() {'
  grep -v '^#include' "$work/readme/snippet"
  echo '  return st == strideplan::Status::Ok && out.feasible && out.touchdown == 13 ? 0 : 1;'
  echo '}'
} >"$work/readme/main.cpp"
cat >"$work/readme/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.21)
project(strideplan_readme LANGUAGES CXX)
find_package(strideplan CONFIG REQUIRED)
add_executable(readme main.cpp)
target_link_libraries(readme PRIVATE strideplan::strideplan)
CMAKE
VIRTUAL_ENV="$work/venv" PATH="$work/venv/bin:$PATH" cmake -S "$work/readme" -B "$work/readme/build" \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$cmake_dir" >"$work/readme-configure.log"
cmake --build "$work/readme/build" >"$work/readme-build.log"
(cd "$(dirname "$table")" && "$work/readme/build/readme")

echo "== the cmake.root entry point's prefix (what scikit-build-core adds to CMAKE_PREFIX_PATH)"
root=$("$vpy" -c "from importlib.metadata import entry_points;import importlib,os
(ep,)=entry_points(group='cmake.root',name='strideplan');print(os.path.dirname(importlib.import_module(ep.value).__file__))")
VIRTUAL_ENV="$work/venv" PATH="$work/venv/bin:$PATH" cmake -S "$repo/tests/consumer/find_package" -B "$work/root" \
  -DSTRIDEPLAN_TABLE="$table" -DCMAKE_PREFIX_PATH="$root" >"$work/root-configure.log"
test "$(sed -n 's/^strideplan_DIR:PATH=//p' "$work/root/CMakeCache.txt")" = "$cmake_dir"

echo "== a controller linking strideplan::strideplan holds no offline code"
offline_symbols='strideplan::(chain_dynamics|chain_point|stance_sdfe|stance_coefficients|stance_ik_two_link|force_map_counts|PlanarChain)'
for exe in "$work/fp/plan_stride" "$work/fp/plan_embedded"; do
  test "$(nm -C "$exe" | grep -c strideplan::)" -gt 0
  if nm -C "$exe" | grep -E "$offline_symbols"; then
    echo "$exe holds offline code (above)" >&2
    exit 1
  fi
done

echo "== wheel consumer checks passed"
