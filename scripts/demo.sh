#!/usr/bin/env bash
# The main job on the built-in piece: install, build, print the fingering, render the audio.
# Outputs go to ./out/.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
mkdir -p out
g=./build/src/app/guitarist
"$g" tab
"$g" tab --format csv -o out/romance.csv
"$g" render -o out/romance.wav
echo "demo: wrote out/romance.csv and out/romance.wav"
