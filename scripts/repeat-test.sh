#!/usr/bin/env bash
# Runs one test many times and counts the failures, optionally beside a busy loop on every core: for
# races that show once in tens of runs (the JACK-server-death path under ThreadSanitizer was one).
#   scripts/repeat-test.sh TEST_BINARY GTEST_FILTER RUNS [--load]
# e.g. scripts/repeat-test.sh build-tsan/tests/live/test_live '*KillingTheJack*' 40 --load
# The sanitizer options are scripts/sanitize.sh's unless already set. Each failed run's output is
# kept as ${TMPDIR:-/tmp}/repeat-test.RUN.log.
set -euo pipefail
[[ $# -ge 3 ]] || { echo "usage: $0 TEST_BINARY GTEST_FILTER RUNS [--load]" >&2; exit 2; }
binary=$1 filter=$2 runs=$3 load=${4:-}
[[ -x $binary ]] || { echo "repeat-test: $binary: not an executable" >&2; exit 2; }
supp_dir=$(cd "$(dirname "$0")" && pwd)
export TSAN_OPTIONS=${TSAN_OPTIONS:-"halt_on_error=1:second_deadlock_stack=1:suppressions=$supp_dir/tsan.supp"}
export ASAN_OPTIONS=${ASAN_OPTIONS:-"halt_on_error=1:detect_leaks=1"}
export LSAN_OPTIONS=${LSAN_OPTIONS:-"suppressions=$supp_dir/lsan.supp:print_suppressions=0"}
busy=()
cleanup() { [[ ${#busy[@]} -eq 0 ]] || kill "${busy[@]}" 2>/dev/null || true; }
trap cleanup EXIT
if [[ $load == --load ]]; then
  for _ in $(seq "$(nproc)"); do (while :; do :; done) & busy+=($!); done
fi
failed=0
for run in $(seq "$runs"); do
  log=${TMPDIR:-/tmp}/repeat-test.$run.log
  if "$binary" --gtest_filter="$filter" > "$log" 2>&1; then
    rm -f "$log"
  else
    failed=$((failed + 1))
    echo "repeat-test: run $run failed: $log"
  fi
done
echo "repeat-test: $failed of $runs runs failed${load:+ (beside $(nproc) busy loops)}"
[[ $failed -eq 0 ]]
