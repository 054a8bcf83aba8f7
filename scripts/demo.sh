#!/usr/bin/env bash
# The main job on the built-in piece (the anonymous Romance): install, build, print the fingering,
# render what the hands play to a WAV with its note-by-note report, and the animated guitarist to an
# MP4 (headless under xvfb-run when there is no display). Outputs go to ./out/.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
GTR_TARGET=guitarist ./scripts/build.sh
mkdir -p out
g=./build/src/app/guitarist
"$g" tab
"$g" tab --format csv -o out/romance.csv
"$g" render -o out/romance.wav --report out/romance.json
# Software OpenGL (llvmpipe) is far slower than real time: a smaller video keeps the demo short.
run=()
[[ -n "${DISPLAY:-}" ]] || run=(xvfb-run -a -s "-screen 0 1920x1080x24")
"${run[@]}" "$g" render -o out/romance.mp4 --resolution 854x480 --fps 30
echo "demo: wrote out/romance.csv, out/romance.wav, out/romance.json and out/romance.mp4"
