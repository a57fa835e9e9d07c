#!/usr/bin/env bash
# Consumer checks: install strideplan to a temporary prefix, whose include/ must hold exactly the
# public headers and what they include (the include closure of cpp/include/strideplan/*.hpp),
# each of which compiles alone with -I<prefix>/include and Eigen; then build
# cpp/examples/plan_stride.cpp against strideplan
#   0. with -I<prefix>/include, Eigen and the installed library alone,
#   1. found with find_package(strideplan CONFIG) in the prefix, and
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

echo "== the installed headers are the public ones and what they include, no more"
# The closure of the public headers (cpp/include/strideplan/*.hpp and the generated version.hpp)
# under their "strideplan/..." includes, from the sources, against what the prefix holds.
closure=$(mktemp "${TMPDIR:-/tmp}/strideplan-closure.XXXXXX")
todo=$(cd "$repo/cpp/include" && ls strideplan/*.hpp)
: >"$closure"
while [[ -n "$todo" ]]; do
  next=
  for h in $todo; do
    grep -qxF "$h" "$closure" && continue
    echo "$h" >>"$closure"
    src=$repo/cpp/include/$h
    [[ -f "$src" ]] || continue # version.hpp: generated, includes nothing of strideplan
    next+=" $(sed -n 's|^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]\(strideplan/[^>"]*\)[>"].*|\1|p' "$src")"
  done
  todo=$next
done
echo strideplan/version.hpp >>"$closure"
sort -u "$closure" -o "$closure"
(cd "$work/prefix/include" && find . -type f | sed 's|^\./||' | sort) >"$work/installed-headers.txt"
if ! diff -u "$closure" "$work/installed-headers.txt"; then
  echo "installed headers (+) differ from the public headers' include closure (-)" >&2
  rm -f "$closure"
  exit 1
fi
rm -f "$closure"
echo "$(wc -l <"$work/installed-headers.txt") headers: $(tr '\n' ' ' <"$work/installed-headers.txt")"

echo "== a consumer built with -I<prefix>/include and Eigen alone"
# Each public header compiles on its own, and plan_stride.cpp links the installed library: no
# header reaches back into the source tree.
eigen=
for d in ${prefix_path//;/ } /usr /usr/local; do
  if [[ -f "$d/include/eigen3/Eigen/Core" ]]; then
    eigen=$d/include/eigen3
    break
  fi
done
[[ -n "$eigen" ]] || { echo "no Eigen (include/eigen3/Eigen/Core) under CMAKE_PREFIX_PATH or /usr" >&2; exit 1; }
lib=$(find "$work/prefix" -name 'libstrideplan.a' -o -name 'libstrideplan.so' | head -n 1)
[[ -n "$lib" ]] || { echo "no libstrideplan under $work/prefix" >&2; exit 1; }
mkdir -p "$work/bare"
for h in $(cd "$work/prefix/include" && ls strideplan/*.hpp); do
  printf '#include <%s>\n#include <%s>\n' "$h" "$h" >"$work/bare/one.cpp" # twice: include guards
  "${CXX:-c++}" -std=c++17 -Wall -Wextra -Werror -fsyntax-only -I"$work/prefix/include" \
    -isystem "$eigen" "$work/bare/one.cpp"
done
"${CXX:-c++}" -std=c++17 -O2 -I"$work/prefix/include" -isystem "$eigen" \
  -o "$work/bare/plan_stride" "$repo/cpp/examples/plan_stride.cpp" "$lib"
"$work/bare/plan_stride" "$table"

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
