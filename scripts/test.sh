#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test: the Release build,
# then the core suites again under AddressSanitizer and UBSan, then the
# format check. ENGRAM_SANITIZE_TESTS=0 skips the sanitizer pass.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install_deps.sh

echo "== build (Release)"
scripts/build.sh build Release
echo "== tests (Release)"
(cd build && ctest --output-on-failure -j 2 --timeout 900)

# The sanitizer pass covers every C++ test binary (labels = binary names),
# with the engramd and engram they start built the same way. The Python and
# browser tests drive the Release build only. ENGRAM_SANITIZE_SUITES
# overrides the list.
SANITIZE_SUITES=${ENGRAM_SANITIZE_SUITES:-"common_tests perception_tests models_tests storage_tests api_tests server_tests clients_tests tools_tests models_cli_tests grasp_bench_tests"}
if [[ "${ENGRAM_SANITIZE_TESTS:-1}" != 0 ]]; then
  echo "== build (address,undefined sanitizers): $SANITIZE_SUITES"
  scripts/build.sh build-asan Sanitize -DENGRAM_SANITIZE=address,undefined \
    -DENGRAM_BUILD_BENCH=OFF -- engramd engram $SANITIZE_SUITES
  echo "== tests (sanitizers)"
  labels="^($(echo $SANITIZE_SUITES | tr ' ' '|'))\$"
  (cd build-asan && ASAN_OPTIONS=detect_leaks=0 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --output-on-failure -j 2 --timeout 1800 -L "$labels")
fi

echo "== format check"
scripts/check_format.sh
