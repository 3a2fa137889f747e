#!/usr/bin/env bash
# scripts/build.sh [BUILD_DIR] [BUILD_TYPE] [extra cmake args...]
# Configures once, then builds incrementally with both cores.
set -euo pipefail
cd "$(dirname "$0")/.."
# ccache hashes paths relative to the checkout, so a fresh clone in another
# folder (CI's) reuses what an earlier build compiled.
export CCACHE_BASEDIR="$PWD"
export CCACHE_NOHASHDIR=1
# Precompiled headers (CMakeLists.txt, ENGRAM_PCH) are cached only with
# these: the PCH's own defines and timestamps are not part of the result.
export CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
BUILD_DIR=${1:-build}
BUILD_TYPE=${2:-Release}
shift $(( $# > 2 ? 2 : $# ))
# Extra cmake arguments, then optionally `-- TARGET...` to build only those.
cmake_args=()
targets=()
while (($#)); do
  if [[ "$1" == "--" ]]; then shift; targets=("$@"); break; fi
  cmake_args+=("$1"); shift
done
if [[ ! -f "$BUILD_DIR/CMakeCache.txt" ]]; then
  # Ninja when present: it schedules both cores better than make and logs
  # each step's time (build/.ninja_log, read in docs/testing.md).
  generator=()
  if command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); fi
  cmake -S . -B "$BUILD_DIR" "${generator[@]}" -DCMAKE_BUILD_TYPE="$BUILD_TYPE" \
    "${cmake_args[@]}"
fi
if ((${#targets[@]})); then
  cmake --build "$BUILD_DIR" -j "${ENGRAM_JOBS:-2}" --target "${targets[@]}"
else
  cmake --build "$BUILD_DIR" -j "${ENGRAM_JOBS:-2}"
fi
