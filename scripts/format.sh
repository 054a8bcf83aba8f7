#!/usr/bin/env bash
# The tree in the style of .clang-format (clang-format 14, Debian 12's): `scripts/format.sh` rewrites
# the C++ files in place, `scripts/format.sh --check` lists the files that differ and fails (CI).
# Not formatted: include/gtr/fingering/fitted_model.h, which `guitarist eval --fit --write-defaults`
# writes (a refit must not need a formatting pass to pass CI).
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format >/dev/null || ./scripts/install-deps.sh >/dev/null
mapfile -t files < <(git ls-files '*.cpp' '*.h' | grep -v '^include/gtr/fingering/fitted_model\.h$')
if [[ ${1:-} == --check ]]; then
  bad=()
  for f in "${files[@]}"; do clang-format --dry-run -Werror "$f" >/dev/null 2>&1 || bad+=("$f"); done
  if [[ ${#bad[@]} -gt 0 ]]; then
    printf 'format: not in the style of .clang-format (run scripts/format.sh): %s\n' "${bad[@]}"
    exit 1
  fi
  echo "format: ${#files[@]} files in style"
else
  clang-format -i "${files[@]}"
fi
