#!/usr/bin/env bash
# The release sdist: built by `python -m build --sdist` (pyproject.toml's sdist include/exclude),
# it holds what a wheel build needs (CMake files, the core, the binding, the package, the tables)
# and none of the tests, benchmarks, docs or CI; CMake configures it as pip's wheel build does.
# Usage: tests/consumer/sdist.sh [WORK_DIR]   (CMAKE_PREFIX_PATH: where Eigen's config lies)
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
py=${PYTHON:-python3}
if [[ $# -ge 1 && -n "$1" ]]; then
  mkdir -p "$1"
  work=$(cd "$1" && pwd)
else
  work=$(mktemp -d "${TMPDIR:-/tmp}/strideplan-sdist.XXXXXX")
  trap 'rm -rf "$work"' EXIT
fi
rm -rf "$work/dist" "$work/src" "$work/build"
"$py" -m build --sdist --outdir "$work/dist" "$repo" >/dev/null
sdist=$(ls "$work/dist"/strideplan-*.tar.gz)
echo "sdist: $(basename "$sdist"), $(stat -c %s "$sdist") B"
tar -tzf "$sdist" | sed 's|^[^/]*/||' | sort >"$work/files.txt"
for need in pyproject.toml CMakeLists.txt LICENSE README.md cpp/CMakeLists.txt \
  cpp/src/planner.cpp cpp/include/strideplan/planner.hpp cpp/bindings/module.cpp \
  cmake/StrideplanEigen.cmake python/strideplan/__init__.py python/strideplan/py.typed \
  tables/front_leg.sptable tables/rear_leg.sptable tables/MANIFEST.json; do
  grep -qx "$need" "$work/files.txt" || { echo "FAIL: the sdist lacks $need" >&2; exit 1; }
done
if grep -E '^(tests|bench|docs|examples|build|\.ci|\.git)/' "$work/files.txt"; then
  echo "FAIL: the sdist holds the files above (tests, benchmarks, docs, build or CI)" >&2
  exit 1
fi
mkdir -p "$work/src"
tar -xzf "$sdist" -C "$work/src" --strip-components=1
# The wheel build's configuration (pyproject.toml [tool.scikit-build.cmake.define]).
cmake -S "$work/src" -B "$work/build" -DSTRIDEPLAN_BUILD_PYTHON=ON -DSTRIDEPLAN_INSTALL=ON \
  -Dpybind11_DIR="$("$py" -m pybind11 --cmakedir)" -DPython_EXECUTABLE="$(command -v "$py")" \
  >"$work/configure.log" || { cat "$work/configure.log" >&2; exit 1; }
echo "sdist OK: $(wc -l <"$work/files.txt") files, configures"
