#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test: the Release build,
# then the whole suite again under AddressSanitizer and UBSan, then the
# format check. ENGRAM_SANITIZE_TESTS=0 skips the sanitizer pass.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install_deps.sh

echo "== build (Release)"
scripts/build.sh build Release
echo "== tests (Release)"
(cd build && ctest --output-on-failure -j 2 --timeout 900)

if [[ "${ENGRAM_SANITIZE_TESTS:-1}" != 0 ]]; then
  echo "== build (address,undefined sanitizers)"
  scripts/build.sh build-asan RelWithDebInfo -DENGRAM_SANITIZE=address,undefined \
    -DENGRAM_BUILD_BENCH=OFF
  echo "== tests (sanitizers)"
  (cd build-asan && ASAN_OPTIONS=detect_leaks=0 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --output-on-failure -j 2 --timeout 1800)
fi

echo "== format check"
scripts/check_format.sh
