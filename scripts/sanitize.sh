#!/usr/bin/env bash
# Sanitizer jobs: `scripts/sanitize.sh [asan|tsan|all]` (default all).
#   asan: the whole suite built with AddressSanitizer + UndefinedBehaviorSanitizer (GTR_SANITIZE, any report
#         aborts the test) and every test run, under a private Xvfb like scripts/test.sh, except the sweeps
#         that repeat one path over a whole corpus (below): they are half the ASan time, the plain run has them,
#         and the fuzzers and the midi-edge corpus (kept here) are where bad bytes meet the readers.
#   tsan: a ThreadSanitizer build (GTR_SANITIZE_THREAD, without the renderer) of the real-time paths: the live and perform suites
#         (the JACK tests included) and the app suite's play/live tests.
# Benchmarks are not built here (they are never run by CI). Build dirs: build-asan, build-tsan.
set -euo pipefail
cd "$(dirname "$0")/.."
job=${1:-all}
jobs=${GTR_JOBS:-$(nproc)}
./scripts/install-deps.sh >/dev/null
supp_dir=$PWD/scripts
run=()
[[ -n "${DISPLAY:-}" ]] || run=(xvfb-run -a -s "-screen 0 1920x1080x24")
# ccache, when there is one, is shared with the plain build's cache (different flags: different entries).
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
# -O1 -g1: the sanitizers' own advice (fast enough, whole stacks, line numbers) and about half the
# compile time of -O2 -g; NDEBUG as in the plain build, so the tests check the same code.
# GTR_UNITY_APP as in scripts/test.sh (CLI11 costs ~18 s of CPU per file under ASan).
opt=(-DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG"
     "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" -DGTR_UNITY_APP=ON)

if [[ $job == asan || $job == all ]]; then
  start=$(date +%s)
  cmake -S . -B build-asan -G Ninja "${opt[@]}" "${launcher[@]}" -DGTR_SANITIZE=ON -DGTR_WERROR=ON \
    -DGTR_BUILD_BENCHMARKS=OFF >/dev/null
  cmake --build build-asan -j "$jobs"
  built=$(date +%s)
  # halt_on_error: the first report fails the test; leaks are reports too (the suppressions name only
  # what leaks inside system libraries, see scripts/lsan.supp).
  export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:strict_init_order=1:detect_stack_use_after_return=1"
  export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
  export LSAN_OPTIONS="suppressions=$supp_dir/lsan.supp:print_suppressions=0"
  # The corpus sweeps: tab + render of every classtab-midi file (one test per file), the two UTF-8
  # checks over whole corpora, and the Dask cluster run (two ASan workers starting Python, 3 min).
  # GTR_ASAN_ALL=1 runs them too.
  skip='^app\.(Cli/EveryClassTabMidiFile|Corpora|BatchDask)\.'
  [[ -z "${GTR_ASAN_ALL:-}" ]] || skip='^$'
  "${run[@]}" ctest --test-dir build-asan --output-on-failure -j "$jobs" --timeout 1200 -E "$skip"
  echo "sanitize: asan build $(( built - start )) s, tests $(( $(date +%s) - built )) s"
fi

if [[ $job == tsan || $job == all ]]; then
  start=$(date +%s)
  # Only what the threaded paths need: no renderer (the tests run --no-window), no benchmarks, and
  # only the four targets below are built.
  cmake -S . -B build-tsan -G Ninja "${opt[@]}" "${launcher[@]}" -DGTR_SANITIZE_THREAD=ON -DGTR_WERROR=ON \
    -DGTR_BUILD_BENCHMARKS=OFF -DGTR_WITH_RENDER=OFF >/dev/null
  cmake --build build-tsan -j "$jobs" --target guitarist test_live test_perform test_app_play
  built=$(date +%s)
  export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$supp_dir/tsan.supp"
  "${run[@]}" ctest --test-dir build-tsan --output-on-failure -j "$jobs" --timeout 1200 \
    -R '^(live|perform|app_play)\.'
  echo "sanitize: tsan build $(( built - start )) s, tests $(( $(date +%s) - built )) s"
fi
