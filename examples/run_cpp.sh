#!/usr/bin/env bash
# Build and run the C++ examples of this folder (examples/*.cpp) against a CMake build tree of
# the repository: the build tree is installed to a temporary prefix, and a throwaway consumer
# project (find_package(strideplan CONFIG), as a controller would use it) builds every
# examples/*.cpp and runs it on the shipped front table.
# Usage: examples/run_cpp.sh BUILD_DIR [WORK_DIR]
#   BUILD_DIR  a configured and built tree, e.g. cmake -S . -B build/cpp && cmake --build build/cpp
#   WORK_DIR   prefix and consumer build (kept); default a temporary directory, removed at exit
# Eigen: system libeigen3-dev, or set CMAKE_PREFIX_PATH (e.g. the cmeel.prefix of a venv).
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
[[ $# -ge 1 ]] || { echo "usage: $0 BUILD_DIR [WORK_DIR]" >&2; exit 2; }
build=$(cd "$1" && pwd)
if [[ $# -ge 2 && -n "$2" ]]; then
  mkdir -p "$2"
  work=$(cd "$2" && pwd)
else
  work=$(mktemp -d "${TMPDIR:-/tmp}/strideplan-examples.XXXXXX")
  trap 'rm -rf "$work"' EXIT
fi
prefix_path=${CMAKE_PREFIX_PATH:-}
table=$repo/tables/front_leg.sptable

cmake --build "$build" -j"${JOBS:-2}" >"$work/build.log"
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log"

mkdir -p "$work/src"
{
  echo 'cmake_minimum_required(VERSION 3.21)'
  echo 'project(strideplan_examples LANGUAGES CXX)'
  echo 'find_package(strideplan CONFIG REQUIRED)'
  for src in "$repo"/examples/*.cpp; do
    name=example_$(basename "$src" .cpp)
    echo "add_executable($name \"$src\")"
    echo "target_link_libraries($name PRIVATE strideplan::strideplan)"
  done
} >"$work/src/CMakeLists.txt"
cmake -S "$work/src" -B "$work/consumer" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix${prefix_path:+;$prefix_path}" >"$work/configure.log"
cmake --build "$work/consumer" -j"${JOBS:-2}" >"$work/consumer-build.log"

for src in "$repo"/examples/*.cpp; do
  name=example_$(basename "$src" .cpp)
  echo "== $(basename "$src")"
  "$work/consumer/$name" "$table"
done
