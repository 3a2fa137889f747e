#!/usr/bin/env bash
# fuzz/make_corpus.sh: rewrites the seed corpus (fuzz/corpus/<target>/) from
# `engram datagen` output, seeded, with engram's own encoders
# (fuzz/make_corpus.cc). Only needed when a format changes; the corpus is
# committed. Needs the engram CLI (ENGRAM=path, default build/tools/engram:
# scripts/build.sh build Release -- engram); builds its writer in the fuzz
# tree (build-fuzz/). The reproducers of fixed findings
# (fuzz/corpus/<target>/crash-*, oom-*) are kept.
set -euo pipefail
cd "$(dirname "$0")/.."
ENGRAM=${ENGRAM:-build/tools/engram}
GEN=build-fuzz/fuzz/fuzz_make_corpus
[[ -x "$ENGRAM" ]] || { echo "no engram CLI at $ENGRAM" >&2; exit 1; }
CC=clang CXX=clang++ scripts/build.sh build-fuzz Sanitize -DENGRAM_FUZZ=ON \
  -- fuzz_make_corpus
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$ENGRAM" datagen "$work/views" --categories mug,bowl --instances 1 \
  --views-per-pose 1 --seed 7 >/dev/null
"$ENGRAM" datagen "$work/scenes" --mode scenes --scenes 1 --objects 2,2 \
  --seed 7 >/dev/null
mkdir -p fuzz/corpus
# Generated seeds are replaced, reproducers stay.
find fuzz/corpus -type f ! -name 'crash-*' ! -name 'oom-*' \
  ! -name 'leak-*' ! -name 'timeout-*' -delete
ASAN_OPTIONS=detect_leaks=0 "$GEN" "$work/views" "$work/scenes/scene_1.pcd" \
  fuzz/corpus
du -sh fuzz/corpus/*
