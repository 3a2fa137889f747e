#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test once, in one tree
# built with AddressSanitizer and UBSan compiled in (build-test/, libraries
# at -O1 with line tables, test files at -O0; docs/testing.md "Build time"),
# then every fuzz target for a few seconds (scripts/fuzz.sh), then the format
# check.
# ENGRAM_SANITIZE_TESTS=0 runs the same tests on the plain Release tree
# (build/, the one scripts/run.sh starts) instead.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install_deps.sh

if [[ "${ENGRAM_SANITIZE_TESTS:-1}" != 0 ]]; then
  echo "== build (address and undefined sanitizers)"
  scripts/build.sh build-test Sanitize \
    -DENGRAM_SANITIZE=address,undefined
  echo "== tests (sanitizers)"
  # Every sanitizer report fails the test that made it; leak checking is
  # off.
  (cd build-test && ASAN_OPTIONS=detect_leaks=0 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --output-on-failure -j 2 --timeout 1800)
  # Every decoder a client or a stored byte reaches, a few seconds each
  # under libFuzzer (build-fuzz/, clang; docs/testing.md "Fuzzing").
  # ENGRAM_FUZZ_SECONDS=0 skips it.
  if [[ "${ENGRAM_FUZZ_SECONDS:-5}" != 0 ]]; then
    echo "== fuzz (libFuzzer, ${ENGRAM_FUZZ_SECONDS:-5} s a target)"
    scripts/fuzz.sh "${ENGRAM_FUZZ_SECONDS:-5}"
  fi
else
  echo "== build (Release)"
  scripts/build.sh build Release
  echo "== tests (Release)"
  (cd build && ctest --output-on-failure -j 2 --timeout 900)
fi

echo "== format check"
scripts/check_format.sh
