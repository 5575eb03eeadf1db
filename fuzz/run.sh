#!/usr/bin/env bash
# `make fuzz`: runs every libFuzzer target of a build for the given seconds, `jobs` at a time.
# Each starts from its committed seed corpus (fuzz/corpus/<target>, only read) and from what
# earlier runs of this build found (<build>/fuzz/<target>/corpus); a crash, a sanitizer report,
# a timeout or running out of memory is written to <build>/fuzz/<target>/ and fails the run.
#   usage: fuzz/run.sh <build folder> <seconds> [jobs]
set -euo pipefail
build=$(realpath "$1")
seconds=$2
jobs=${3:-2}
here=$(realpath "$(dirname "$0")")
targets=(csv npy model views image session)
export ASAN_OPTIONS=abort_on_error=1:detect_leaks=1:strict_string_checks=1
export LSAN_OPTIONS=suppressions=$here/../tests/sanitize/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

run() {
  local target=$1 out=$build/fuzz/$1
  mkdir -p "$out/corpus"
  # -timeout: one input may take 10 s (a decoder on a large valid image); -rss_limit_mb: the
  # limits of fuzz_util.cpp keep every input far below it.
  if (cd "$out" && "$build/bin/fuzz_$target" -max_total_time="$seconds" -timeout=10 \
        -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$out/" \
        "$out/corpus" "$here/corpus/$target" >"$out/log" 2>&1); then
    echo "fuzz: $target: $(grep -m1 -o 'Done [0-9]* runs in [0-9]* second' "$out/log" || echo done), no failure"
  else
    echo "fuzz: $target FAILED; the input and the report: $out/ (crash-*, timeout-*, oom-*; log)" >&2
    grep -E 'ERROR|runtime error|SUMMARY|terminate|what\(\)' "$out/log" | head -5 >&2
    # The input itself, so that a failure on another machine (CI) can be replayed from its log
    # alone: a harness may have sent the standard error elsewhere when it died (the image
    # decoders' messages are captured), and then the log says nothing.
    for artifact in "$out"/crash-* "$out"/timeout-* "$out"/oom-* "$out"/leak-*; do
      [ -f "$artifact" ] || continue
      echo "fuzz: $target: $(basename "$artifact") ($(stat -c %s "$artifact") bytes; the first 512 as hex):" >&2
      head -c 512 "$artifact" | od -A x -t x1z -v >&2
    done
    return 1
  fi
}

status=0
pids=()
for target in "${targets[@]}"; do
  run "$target" &
  pids+=($!)
  if [ ${#pids[@]} -ge "$jobs" ]; then
    wait "${pids[0]}" || status=1
    pids=("${pids[@]:1}")
  fi
done
for pid in "${pids[@]}"; do wait "$pid" || status=1; done
exit $status
