#!/usr/bin/env bash
# Consumer checks: build cpp/examples/plan_stride.cpp against strideplan
#   1. installed to a temporary prefix and found with find_package(strideplan CONFIG), and
#   2. added with add_subdirectory,
# then run both on a table; and cpp/examples/plan_embedded.cpp with the same table compiled in
# by strideplan_embed_table(), checked against the file.
# Usage: tests/consumer/run.sh [WORK_DIR [TABLE]]
#   WORK_DIR  build/install directory (kept); default a temporary directory, removed at exit
#   TABLE     default tables/front_leg.sptable, else a synthetic table written by
#             tests/cpp/make_synthetic_table.cpp
# Eigen: system libeigen3-dev, or set CMAKE_PREFIX_PATH (e.g. the cmeel.prefix of a venv).
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
if [[ $# -ge 1 && -n "$1" ]]; then
  mkdir -p "$1"
  work=$(cd "$1" && pwd)
else
  work=$(mktemp -d "${TMPDIR:-/tmp}/strideplan-consumer.XXXXXX")
  trap 'rm -rf "$work"' EXIT
fi
jobs=${JOBS:-2}
prefix_path=${CMAKE_PREFIX_PATH:-}

table=${2:-$repo/tables/front_leg.sptable}
if [[ ! -f "$table" ]]; then
  echo "== no $table: writing a synthetic table"
  "${CXX:-c++}" -std=c++17 -O1 -o "$work/make_table" "$repo/tests/cpp/make_synthetic_table.cpp"
  table=$work/synthetic.sptable
  "$work/make_table" "$table"
fi

echo "== strideplan: build + install to $work/prefix"
cmake -S "$repo" -B "$work/build" -DCMAKE_BUILD_TYPE=Release -DSTRIDEPLAN_BUILD_TESTS=OFF \
  -DSTRIDEPLAN_BUILD_EXAMPLES=OFF -DCMAKE_INSTALL_PREFIX="$work/prefix" \
  ${prefix_path:+-DCMAKE_PREFIX_PATH="$prefix_path"} >"$work/configure.log"
cmake --build "$work/build" -j"$jobs" >"$work/build.log"
cmake --install "$work/build" >"$work/install.log"
test -f "$work/prefix/include/strideplan/strideplan.hpp"
test -f "$work/prefix/include/strideplan/version.hpp"

echo "== consumer 1: find_package(strideplan CONFIG)"
cmake -S "$repo/tests/consumer/find_package" -B "$work/fp" -DCMAKE_BUILD_TYPE=Release \
  -DSTRIDEPLAN_TABLE="$table" -DCMAKE_PREFIX_PATH="$work/prefix${prefix_path:+;$prefix_path}" >"$work/fp-configure.log"
cmake --build "$work/fp" -j"$jobs" >"$work/fp-build.log"
"$work/fp/plan_stride" "$table"
"$work/fp/plan_embedded" "$table"

echo "== consumer 2: add_subdirectory(strideplan)"
cmake -S "$repo/tests/consumer/add_subdirectory" -B "$work/as" -DCMAKE_BUILD_TYPE=Release \
  -DSTRIDEPLAN_TABLE="$table" \
  ${prefix_path:+-DCMAKE_PREFIX_PATH="$prefix_path"} >"$work/as-configure.log"
cmake --build "$work/as" -j"$jobs" >"$work/as-build.log"
"$work/as/plan_stride" "$table"
"$work/as/plan_embedded" "$table"

echo "== a controller linking strideplan::strideplan holds no offline code"
# The offline kernels' entry points (chain dynamics, stance model and tabulation coefficients,
# force-map counter) live in strideplan::offline; none may reach a controller's binary.
offline_symbols='strideplan::(chain_dynamics|chain_point|stance_sdfe|stance_coefficients|stance_ik_two_link|force_map_counts|PlanarChain)'
for exe in "$work/fp/plan_stride" "$work/fp/plan_embedded" "$work/as/plan_stride" \
  "$work/as/plan_embedded"; do
  test "$(nm -C "$exe" | grep -c strideplan::)" -gt 0 # the check can see strideplan's symbols
  if nm -C "$exe" | grep -E "$offline_symbols"; then
    echo "$exe holds offline code (above)" >&2
    exit 1
  fi
done
test ! -e "$work/prefix/include/strideplan/stance.hpp" # offline headers are not installed
test ! -e "$work/prefix/include/strideplan/chain_dynamics.hpp"
test ! -e "$work/prefix/include/strideplan/forcemap.hpp"

echo "== consumer checks passed"
