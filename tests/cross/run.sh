#!/usr/bin/env bash
# Cross builds and their bit checks (docs/embedded.md), as CI runs them:
#   1. aarch64 Linux: configure, build, ctest under qemu-aarch64; the digest
#      (tests/cpp/plan_digest.cpp: every plan, then every envelope of the table with its
#      halfspaces, torques, contains and margin, called from code compiled with fused
#      multiply-adds allowed) of the aarch64 build must equal the native build's, bit for bit;
#   2. Cortex-M7 bare metal (MinSizeRel): the firmware image (cpp/examples/firmware) runs on
#      qemu-system-arm's MPS2-AN500; its digest of the thesis case (with and without the
#      digest's load limit: thesis, thesis_load) must equal the native build's lines of those; its footprint is printed and guarded (the table and its planner
#      layout, read in place from flash, must take no heap and no static RAM); the envelope
#      image (sdfe.cpp) must print the native build's "sdfe" lines.
#
#   tests/cross/run.sh OUT_DIR NATIVE_BUILD_DIR
#
# NATIVE_BUILD_DIR: a native build with the C++ tests (it has tests/cpp/strideplan_plan_digest).
# Environment: CMAKE_PREFIX_PATH (Eigen), PYTHON (default python3), JOBS (default 2), and the
# footprint guards in bytes STRIDEPLAN_FW_PLANNER_FLASH_MAX, STRIDEPLAN_FW_PLANNER_RAM_MAX,
# STRIDEPLAN_FW_STATIC_RAM_MAX (the image's .data + .bss; default: no guard). Needs g++-aarch64-linux-gnu, qemu-user, gcc-arm-none-eabi,
# libnewlib-arm-none-eabi, libstdc++-arm-none-eabi-newlib, qemu-system-arm.
set -euo pipefail
cd "$(dirname "$0")/../.."
ROOT=$PWD
OUT=${1:?usage: tests/cross/run.sh OUT_DIR NATIVE_BUILD_DIR}
NATIVE=${2:?usage: tests/cross/run.sh OUT_DIR NATIVE_BUILD_DIR}
PY=${PYTHON:-python3}
JOBS=${JOBS:-2}
DEMANDS=tests/cpp/bench_demands.txt
mkdir -p "$OUT"
fail() { echo "tests/cross/run.sh: $*" >&2; exit 1; }

"$NATIVE/tests/cpp/strideplan_plan_digest" "$DEMANDS" "$ROOT" >"$OUT/digest.native.txt"

echo "-- aarch64: build, ctest under qemu-aarch64, digest"
cmake -S . -B "$OUT/aarch64" -G Ninja -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake \
  -DCMAKE_BUILD_TYPE=Release -DSTRIDEPLAN_INSTALL=OFF -DCMAKE_PREFIX_PATH="${CMAKE_PREFIX_PATH:-}" >/dev/null
cmake --build "$OUT/aarch64" -j "$JOBS"
ctest --test-dir "$OUT/aarch64" --output-on-failure -j "$JOBS"
qemu-aarch64 -L /usr/aarch64-linux-gnu "$OUT/aarch64/tests/cpp/strideplan_plan_digest" "$DEMANDS" \
  "$ROOT" >"$OUT/digest.aarch64.txt"
diff -u "$OUT/digest.native.txt" "$OUT/digest.aarch64.txt" >"$OUT/digest.aarch64.diff" \
  || { head -40 "$OUT/digest.aarch64.diff"; fail "aarch64 plans differ from the native build's"; }
echo "aarch64 digest: $(wc -l <"$OUT/digest.aarch64.txt") lines, identical to the native build's"

echo "-- Cortex-M7: firmware build, run on qemu-system-arm (mps2-an500), digest, footprint"
cmake -S . -B "$OUT/m7" -G Ninja -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/arm-none-eabi-cortex-m7.cmake \
  -DCMAKE_BUILD_TYPE=MinSizeRel -DSTRIDEPLAN_INSTALL=OFF -DCMAKE_PREFIX_PATH="${CMAKE_PREFIX_PATH:-}" >/dev/null
cmake --build "$OUT/m7" -j "$JOBS"
ctest --test-dir "$OUT/m7" --output-on-failure
FW=$OUT/m7/cpp/examples/firmware/strideplan_firmware.elf
# Semihosting output goes to QEMU's stderr.
timeout 120 qemu-system-arm -M mps2-an500 -nographic -semihosting -kernel "$FW" >"$OUT/firmware.txt" 2>&1 \
  || { cat "$OUT/firmware.txt"; fail "the firmware failed"; }
grep -E '^thesis(_load)? ' "$OUT/digest.native.txt" >"$OUT/digest.native.thesis.txt"
grep -v '^#' "$OUT/firmware.txt" | diff -u "$OUT/digest.native.thesis.txt" - >"$OUT/firmware.diff" \
  || { head -40 "$OUT/firmware.diff"; fail "Cortex-M7 plans differ from the native build's"; }
echo "firmware digest: $(grep -vc '^#' "$OUT/firmware.txt") lines, identical to the native build's"
timeout 120 qemu-system-arm -M mps2-an500 -nographic -semihosting \
  -kernel "$OUT/m7/cpp/examples/firmware/strideplan_firmware_sdfe.elf" >"$OUT/firmware_sdfe.txt" 2>&1 \
  || { cat "$OUT/firmware_sdfe.txt"; fail "the envelope firmware failed"; }
grep '^sdfe ' "$OUT/digest.native.txt" >"$OUT/digest.native.sdfe.txt"
grep '^sdfe ' "$OUT/firmware_sdfe.txt" | diff -u "$OUT/digest.native.sdfe.txt" - >"$OUT/firmware_sdfe.diff" \
  || { head -40 "$OUT/firmware_sdfe.diff"; fail "Cortex-M7 envelopes differ from the native build's"; }
echo "firmware envelope digest: $(grep -c '^sdfe ' "$OUT/firmware_sdfe.txt") lines, identical to the native build's"
GUARDS=(--guard table_heap=0 --guard layout_ram=0 --guard table_ram=0)
[ -n "${STRIDEPLAN_FW_PLANNER_FLASH_MAX:-}" ] && GUARDS+=(--guard "planner_flash=$STRIDEPLAN_FW_PLANNER_FLASH_MAX")
[ -n "${STRIDEPLAN_FW_PLANNER_RAM_MAX:-}" ] && GUARDS+=(--guard "planner_ram=$STRIDEPLAN_FW_PLANNER_RAM_MAX")
[ -n "${STRIDEPLAN_FW_STATIC_RAM_MAX:-}" ] && GUARDS+=(--guard "static_ram=$STRIDEPLAN_FW_STATIC_RAM_MAX")
# The figures, also kept in $OUT/footprint.txt: the Cortex-M7 section of bench/RESULTS.md is
# written from it (python bench/python/report.py ... --footprint $OUT/footprint.txt).
"$PY" cpp/examples/firmware/footprint.py "$FW.map" "$OUT/firmware.txt" "${GUARDS[@]}" \
  >"$OUT/footprint.txt" || { cat "$OUT/footprint.txt"; fail "footprint past its guard"; }
cat "$OUT/footprint.txt"
