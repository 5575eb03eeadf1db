#!/usr/bin/env bash
# The ThreadSanitizer part of `make sanitize`: runs the named test programs of a
# -fsanitize=thread build on 2 OpenMP threads, with LLVM's archer tool loaded so that OpenMP's
# barriers and reductions are known to ThreadSanitizer (without it, libomp's uninstrumented
# synchronisation shows up as races). Any report fails the run.
#   usage: run-tsan-tests.sh <build folder> <test program>...
set -euo pipefail
build=$1
shift
version=$(clang++ -dumpversion | cut -d. -f1)
archer=/usr/lib/llvm-$version/lib/libarcher.so
[ -f "$archer" ] || { echo "run-tsan-tests: $archer is missing (libomp-$version-dev)" >&2; exit 1; }
export OMP_NUM_THREADS=2 OMP_TOOL_LIBRARIES=$archer
# ignore_noninstrumented_modules: libomp's own locking, which TSan cannot see into (archer asks
# for it); our code and Eigen's, all instrumented, stay checked.
export TSAN_OPTIONS=halt_on_error=1:abort_on_error=1:second_deadlock_stack=1:ignore_noninstrumented_modules=1
# archer reports "Archer detected OpenMP application with TSan, supplying OpenMP
# synchronization semantics" when it is active; ARCHER_OPTIONS=verbose=1 makes it say so.
export ARCHER_OPTIONS=verbose=1
failed=()
for test in "$@"; do
  start=$(date +%s)
  if ! "$build/bin/$test" --gtest_brief=1 >"$build/$test.tsan.log" 2>&1; then
    failed+=("$test")
    tail -40 "$build/$test.tsan.log" >&2
  elif ! grep -q 'Archer detected OpenMP application with TSan' "$build/$test.tsan.log"; then
    echo "run-tsan-tests: $test ran without archer, so its OpenMP synchronisation was unseen" >&2
    failed+=("$test")
  fi
  echo "tsan: $test $( [ ${#failed[@]} -gt 0 ] && [ "${failed[-1]}" = "$test" ] && echo FAILED || echo passed) in $(( $(date +%s) - start )) s"
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "run-tsan-tests: ThreadSanitizer failed in: ${failed[*]} (logs: $build/<test>.tsan.log)" >&2
  exit 1
fi
