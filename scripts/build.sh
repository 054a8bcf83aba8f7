#!/usr/bin/env bash
# Configures and builds guitarist into ./build (or $GTR_BUILD_DIR). Extra arguments go to cmake.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${GTR_BUILD_DIR:-build}
jobs=${GTR_JOBS:-$(nproc)}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@" >/dev/null
# GTR_TARGET=guitarist builds only the program (the demo); the default builds everything.
cmake --build "$build_dir" -j "$jobs" --target "${GTR_TARGET:-all}"
