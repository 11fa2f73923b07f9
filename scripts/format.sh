#!/usr/bin/env bash
# Formats the C++ sources with the pinned clang-format (Debian 12's clang-format-14, .clang-format).
# Usage: scripts/format.sh           (rewrites the files in place)
#        scripts/format.sh --check   (lists the files that differ and exits 1 if any; run by
#                                     scripts/test.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
formatter=clang-format-14
command -v "$formatter" >/dev/null || { echo "format: $formatter not found (apt-get install clang-format-14)" >&2; exit 2; }
# The tracked sources; outside a git checkout (a source archive), the same folders by name.
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files -- '*.cpp' '*.hpp')
else
  mapfile -t files < <(find apps bench src tests tools -name '*.cpp' -o -name '*.hpp' | sort)
fi
if [ "${1:-}" = "--check" ]; then
  bad=()
  for f in "${files[@]}"; do
    "$formatter" --style=file "$f" | cmp -s - "$f" || bad+=("$f")
  done
  if [ ${#bad[@]} -gt 0 ]; then
    echo "format: ${#bad[@]} file(s) differ from $formatter's format (run scripts/format.sh):" >&2
    printf '  %s\n' "${bad[@]}" >&2
    exit 1
  fi
  echo "format: ${#files[@]} files formatted as .clang-format says"
else
  "$formatter" --style=file -i "${files[@]}"
fi
