#!/usr/bin/env bash
# scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]
# Builds the libFuzzer tree (build-fuzz/, clang, -DENGRAM_FUZZ=ON: only the
# fuzz targets and what they need) and runs each target (all by default)
# for SECONDS_PER_TARGET (default 10; 0 builds only) on a copy of its seed
# corpus (fuzz/corpus/<target>/), ENGRAM_JOBS (default 2) at a time. Fails on any crash,
# sanitizer report, leak, timeout or allocation beyond the limits below;
# the reproducer is kept in build-fuzz/findings/<target>/ and the log's end
# printed. A campaign: scripts/fuzz.sh 600 (docs/testing.md "Fuzzing").
# ENGRAM_FUZZ_KEEP_CORPUS=DIR keeps each run's grown corpus in DIR/<target>.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
SECONDS_PER_TARGET=${1:-10}
shift $(($# > 0 ? 1 : 0))

echo "== build (libFuzzer, address and undefined sanitizers)"
CC=clang CXX=clang++ scripts/build.sh build-fuzz Sanitize -DENGRAM_FUZZ=ON
# 0 seconds: build only (libFuzzer would read -max_total_time=0 as forever).
if [[ "$SECONDS_PER_TARGET" == 0 ]]; then exit 0; fi

targets=("$@")
if ((${#targets[@]} == 0)); then
  for dir in fuzz/corpus/*/; do targets+=("$(basename "$dir")"); done
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# One target's run; its report goes to $work/$t/report, "failed" marks a
# finding.
fuzz_one() {
  local t=$1 status=0 before after runs
  mkdir -p "$work/$t/corpus" "$work/$t/artifacts"
  # A copy: a run adds what it finds, the tree's corpus stays as committed.
  cp fuzz/corpus/"$t"/* "$work/$t/corpus/"
  before=$(find "$work/$t/corpus" -type f | wc -l)
  # -rss_limit_mb: the whole process; -malloc_limit_mb: any one allocation,
  # far beyond what an input of at most -max_len bytes needs (the server's
  # cloud limits allow a 32 MB decoded PCD body, but only from a compressed
  # body over 360 KB).
  # -timeout: one input taking this long is a failure (a hang).
  (cd "$work/$t" &&
    ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=0 \
    LSAN_OPTIONS=suppressions="$root/fuzz/lsan.supp" \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$root/build-fuzz/fuzz/$t" corpus \
      -max_total_time="$SECONDS_PER_TARGET" -rss_limit_mb=2048 \
      -malloc_limit_mb=128 -timeout=25 -max_len=262144 \
      -artifact_prefix=artifacts/ -print_final_stats=1) \
    >"$work/$t/log" 2>&1 || status=$?
  after=$(find "$work/$t/corpus" -type f | wc -l)
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/$t/log")
  echo "$t: ${SECONDS_PER_TARGET} s, ${runs:-?} executions, corpus $before -> $after" \
    >"$work/$t/report"
  if [[ -n "${ENGRAM_FUZZ_KEEP_CORPUS:-}" ]]; then
    mkdir -p "$ENGRAM_FUZZ_KEEP_CORPUS/$t"
    cp "$work/$t/corpus/"* "$ENGRAM_FUZZ_KEEP_CORPUS/$t/"
    cp "$work/$t/log" "$ENGRAM_FUZZ_KEEP_CORPUS/$t.log"
  fi
  if ((status != 0)) || [[ -n "$(ls "$work/$t/artifacts")" ]]; then
    touch "$work/$t/failed"
    mkdir -p "build-fuzz/findings/$t"
    cp "$work/$t/artifacts/"* "build-fuzz/findings/$t/" 2>/dev/null || true
    cp "$work/$t/log" "build-fuzz/findings/$t/log"
    {
      echo "---- $t failed (exit $status); reproducer in build-fuzz/findings/$t/"
      tail -n 60 "$work/$t/log"
    } >>"$work/$t/report"
  fi
}

# ENGRAM_JOBS targets at a time (default 2, as scripts/build.sh), each one
# process on one core.
for t in "${targets[@]}"; do
  while (($(jobs -rp | wc -l) >= ${ENGRAM_JOBS:-2})); do wait -n || true; done
  fuzz_one "$t" &
done
wait

failed=()
for t in "${targets[@]}"; do
  cat "$work/$t/report"
  if [[ -f "$work/$t/failed" ]]; then failed+=("$t"); fi
done
if ((${#failed[@]})); then
  echo "fuzzing found problems in: ${failed[*]}"
  exit 1
fi
