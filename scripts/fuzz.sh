#!/usr/bin/env bash
# Fuzzes every reader with libFuzzer (clang, ASan + UBSan): `scripts/fuzz.sh [seconds per target] [runs]`.
# Seeds: fuzz/seeds, fuzz/regressions and ../shared/data when present. A crash is saved under
# build-fuzz/artifacts/; copy it to fuzz/regressions/<target>/ so tests/readers replays it forever.
# Long local runs: GTR_FUZZ_TARGETS="smf" GTR_FUZZ_CORPUS=/tmp/gtr-corpus GTR_FUZZ_TIMEOUT=120 nice -n 15 scripts/fuzz.sh 3600 10000000
# (stops at whichever comes first; the final libFuzzer stats are printed and kept in build-fuzz/<target>.log).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
runs=${2:--1}
targets=${GTR_FUZZ_TARGETS:-smf ascii_tab musicxml tfjs_graph}
corpus_root=${GTR_FUZZ_CORPUS:-build-fuzz/corpus}
# Per-input limit in wall seconds; a niced run on a loaded machine needs more (GTR_FUZZ_TIMEOUT=120).
timeout=${GTR_FUZZ_TIMEOUT:-10}
./scripts/install-deps.sh
command -v clang++ >/dev/null || { echo "fuzz: needs clang++ (apt-get install clang libclang-rt-14-dev)"; exit 1; }
CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGTR_FUZZ=ON -DGTR_BUILD_TESTS=OFF \
  -DGTR_BUILD_BENCHMARKS=OFF -DGTR_WITH_AUDIO=OFF -DGTR_WITH_LIVE_MIDI=OFF -DGTR_WITH_RENDER=OFF -DGTR_FETCH_BASIC_PITCH=OFF >/dev/null
cmake --build build-fuzz --target $(for t in $targets; do printf "fuzz_%s " "$t"; done) -j "${GTR_JOBS:-$(nproc)}"
shared=${GTR_SHARED_DATA:-../shared/data}
mkdir -p build-fuzz/artifacts
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}
# The targets run at once (one process each; on 2 cores three 60 s runs take 60 s, not 180 s):
# each still gets its full time. GTR_FUZZ_SERIAL=1 runs them one after another (long local runs).
fuzz_one() {
  local target=$1 corpus=$corpus_root/$1 start
  mkdir -p "$corpus"
  local seeds=(fuzz/regressions/$target)
  [[ -d fuzz/seeds/$target ]] && seeds+=(fuzz/seeds/$target)
  case $target in
    smf) for d in midi-edge classtab-midi; do [[ -d $shared/$d ]] && seeds+=("$shared/$d"); done ;;
    ascii_tab) [[ -d $shared/classtab ]] && { mkdir -p build-fuzz/seed-tabs; cp -n "$shared"/classtab/*.txt build-fuzz/seed-tabs/ 2>/dev/null || true; seeds+=(build-fuzz/seed-tabs); } ;;
  esac
  local extra=()
  [[ -f fuzz/$target.dict ]] && extra+=(-dict="fuzz/$target.dict")  # the format's keywords
  echo "fuzz: $target for ${seconds}s (runs ${runs})"
  start=$(date +%s)
  local ok=0
  ./build-fuzz/fuzz/fuzz_$target "$corpus" "${seeds[@]}" -max_total_time="$seconds" -runs="$runs" -timeout="$timeout" \
     -rss_limit_mb=2048 -max_len=262144 -print_final_stats=1 -artifact_prefix=build-fuzz/artifacts/$target- "${extra[@]}" \
     2>build-fuzz/$target.log || ok=1
  if [[ $ok != 0 ]]; then
    echo "fuzz: $target FAILED, see build-fuzz/$target.log and build-fuzz/artifacts/"
    # What CI's log must show: the error, its stack, and the input that did it.
    grep -E -A40 "==ERROR|runtime error|deadly signal|Timeout|out-of-memory" build-fuzz/$target.log | head -60 | sed "s/^/fuzz: $target /"
    find build-fuzz/artifacts -name "$target-*" -newermt "@$start" | while read -r a; do
      echo "fuzz: $target input $a (base64):"; base64 -w 0 "$a" | head -c 4000; echo
    done
  fi
  echo "fuzz: $target wall $(( $(date +%s) - start )) s"
  grep -E "stat::number_of_executed_units|stat::average_exec_per_sec|stat::peak_rss_mb" build-fuzz/$target.log | sed "s/^/fuzz: $target /"
  return $ok
}
status=0
if [[ -n ${GTR_FUZZ_SERIAL:-} ]]; then
  for target in $targets; do fuzz_one "$target" || status=1; done
else
  pids=()
  for target in $targets; do fuzz_one "$target" & pids+=($!); done
  for pid in "${pids[@]}"; do wait "$pid" || status=1; done
fi
exit $status
