#!/usr/bin/env bash
# Installs what guitarist needs to build, test and run, from Debian 12's packages.
# Idempotent: installs only what is missing, and does nothing when everything is there.
set -euo pipefail

packages=(
  # build
  build-essential cmake ninja-build pkg-config git
  # the build fetches the Basic Pitch model over HTTPS (cmake/BasicPitch.cmake)
  ca-certificates
  # libraries
  libcli11-dev nlohmann-json3-dev libsndfile1-dev librtaudio-dev librtmidi-dev
  libglfw3-dev libglm-dev libgl-dev libgl1-mesa-dri zlib1g-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev libstk-dev
  # the fuzzers (scripts/fuzz.sh): clang with libFuzzer; scripts/format.sh: clang-format
  clang libclang-rt-14-dev clang-format
  # headless devices and tools the tests use: JACK's dummy driver, Xvfb with Mesa, ffmpeg, FluidSynth
  jackd2 libjack-jackd2-dev xvfb xauth ffmpeg fluidsynth fluid-soundfont-gm
  # MuseScore 3 opens our MusicXML in a test (headless, QT_QPA_PLATFORM=offscreen); xmllint checks it is well-formed
  musescore3 libxml2-utils
  # Blender imports our BVH in a test (headless; 79 packages, ~15 s to install on the dev machine)
  blender
  # scripts/batch_dask.py: Dask's distributed scheduler, workers and LocalCluster
  python3-distributed
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: everything is installed"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo=""
[[ $(id -u) -eq 0 ]] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
