#!/usr/bin/env bash
# Installs what is missing, builds everything with warnings as errors, and runs the whole suite.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
# GTR_UNITY_APP: the app's files in batches (CLI11 compiled 3 times, not 12; see src/app/CMakeLists.txt).
GTR_BUILD_DIR=${GTR_BUILD_DIR:-build-ci} ./scripts/build.sh -DGTR_WERROR=ON -DGTR_UNITY_APP=ON
# The renderer's tests need a display: a private Xvfb with Mesa's llvmpipe when there is none.
run=()
[[ -n "${DISPLAY:-}" ]] || run=(xvfb-run -a -s "-screen 0 1920x1080x24")
"${run[@]}" ctest --test-dir "${GTR_BUILD_DIR:-build-ci}" --output-on-failure -j "$(nproc)" --timeout 600
