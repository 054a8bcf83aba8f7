#!/usr/bin/env bash
# Fuzzes every reader with libFuzzer (clang, ASan + UBSan): `scripts/fuzz.sh [seconds per target]`.
# Seeds: fuzz/seeds, fuzz/regressions and ../shared/data when present. A crash is saved under
# build-fuzz/artifacts/; copy it to fuzz/regressions/<target>/ so tests/fuzz replays it forever.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
./scripts/install-deps.sh
command -v clang++ >/dev/null || { echo "fuzz: needs clang++ (apt-get install clang libclang-rt-14-dev)"; exit 1; }
CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGTR_FUZZ=ON -DGTR_BUILD_TESTS=OFF \
  -DGTR_BUILD_BENCHMARKS=OFF -DGTR_WITH_AUDIO=OFF -DGTR_WITH_LIVE_MIDI=OFF -DGTR_WITH_RENDER=OFF >/dev/null
cmake --build build-fuzz --target fuzz_smf fuzz_ascii_tab fuzz_musicxml -j "$(nproc)"
shared=${GTR_SHARED_DATA:-../shared/data}
mkdir -p build-fuzz/artifacts
status=0
for target in smf ascii_tab musicxml; do
  corpus=build-fuzz/corpus/$target
  mkdir -p "$corpus"
  seeds=(fuzz/regressions/$target)
  [[ -d fuzz/seeds/$target ]] && seeds+=(fuzz/seeds/$target)
  case $target in
    smf) for d in midi-edge classtab-midi; do [[ -d $shared/$d ]] && seeds+=("$shared/$d"); done ;;
    ascii_tab) [[ -d $shared/classtab ]] && { mkdir -p build-fuzz/seed-tabs; cp -n "$shared"/classtab/*.txt build-fuzz/seed-tabs/ 2>/dev/null || true; seeds+=(build-fuzz/seed-tabs); } ;;
  esac
  echo "fuzz: $target for ${seconds}s"
  if ! ./build-fuzz/fuzz/fuzz_$target "$corpus" "${seeds[@]}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
       -max_len=262144 -print_final_stats=1 -artifact_prefix=build-fuzz/artifacts/$target- 2>build-fuzz/$target.log; then
    status=1
    echo "fuzz: $target FAILED, see build-fuzz/$target.log and build-fuzz/artifacts/"
  fi
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" build-fuzz/$target.log | sed "s/^/fuzz: $target /"
done
exit $status
