#!/usr/bin/env bash
# What a refactor must leave unchanged: `scripts/output_digest.sh DIR [GUITARIST]` renders the
# built-in piece (default, --fingering global, --performance ideal, --fingering lowest
# --out-of-range skip: WAV and report each), its BVH and tab CSV, dyens' WAV and report, hvlchoro's
# BVH and the tab CSV of every classtab-midi file into DIR, and writes their sha256 (and of stderr)
# to DIR/SHA256SUMS. Two binaries agree when `diff OLD/SHA256SUMS NEW/SHA256SUMS` is empty.
set -euo pipefail
out=$1
g=${2:-build/src/app/guitarist}
g=$(cd "$(dirname "$g")" && pwd)/$(basename "$g")
D=${GTR_SHARED_DATA:-$(cd "$(dirname "$0")/.." && pwd)/../shared/data}/classtab-midi
mkdir -p "$out/csv"
"$g" render -o "$out/builtin.wav" --report "$out/builtin.json" 2>"$out/render.err"
"$g" render -o "$out/global.wav" --fingering global --report "$out/global.json" 2>"$out/global.err"
"$g" render -o "$out/ideal.wav" --performance ideal --report "$out/ideal.json" 2>"$out/ideal.err"
"$g" render -o "$out/lowest.wav" --fingering lowest --out-of-range skip --report "$out/lowest.json" 2>"$out/lowest.err"
"$g" pose --bvh "$out/builtin.bvh" 2>"$out/pose.err"
"$g" tab --format csv >"$out/tab.csv" 2>"$out/tab.err"
if [[ -d $D ]]; then
  "$g" render "$D/dyens_tango_en_skai.mid" -o "$out/dyens.wav" --report "$out/dyens.json" 2>"$out/dyens.err"
  "$g" pose "$D/hvlchoro.mid" --bvh "$out/hvlchoro.bvh" 2>"$out/hvlchoro.err"
  for f in "$D"/*.mid; do "$g" tab "$f" --format csv >"$out/csv/$(basename "$f" .mid).csv" 2>/dev/null || echo "fail $f"; done
else
  echo "output_digest: $D is absent: the built-in piece only"
fi
cd "$out"
sed -i "s#$out#OUT#g; s#$D#DATA#g" ./*.err
sha256sum ./*.wav ./*.json ./*.bvh ./*.err ./*.csv $(ls csv/*.csv 2>/dev/null) >SHA256SUMS
echo "output_digest: $(wc -l <SHA256SUMS) files in $out/SHA256SUMS"
