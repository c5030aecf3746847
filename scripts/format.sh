#!/usr/bin/env bash
# clang-format (.clang-format) over the C++ sources and the kernels' shared headers. With --check
# it rewrites nothing and fails, listing the files that differ; without, it rewrites them.
set -euo pipefail
cd "$(dirname "$0")/.."
check=0
[ "${1:-}" = "--check" ] && check=1
command -v clang-format >/dev/null || bash scripts/setup.sh
mapfile -t files < <(git ls-files '*.cpp' '*.h')
if [ "$check" = 1 ]; then
  bad=()
  for f in "${files[@]}"; do
    clang-format --style=file "$f" | cmp -s - "$f" || bad+=("$f")
  done
  if [ ${#bad[@]} -gt 0 ]; then
    printf 'not in the .clang-format layout (bash scripts/format.sh rewrites them):\n' >&2
    printf '  %s\n' "${bad[@]}" >&2
    exit 1
  fi
  echo "format: ${#files[@]} files in the .clang-format layout"
else
  clang-format --style=file -i "${files[@]}"
fi
