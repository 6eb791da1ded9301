#!/usr/bin/env bash
# Every C++ source formatted by .clang-format (Debian 12's clang-format 14): lists the files that
# are not and fails; --fix formats them in place. Run by ctest (format_check).
#   scripts/check_format.sh [--fix]
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v clang-format > /dev/null; then
  echo "SKIP: clang-format is not installed (scripts/setup.sh --test-deps installs it)"
  exit 0
fi
mapfile -t files < <(find frontend backend sensors map apps test bench \
  \( -name '*.cc' -o -name '*.h' \) -not -path '*/web/*' | sort)
if [ "${1:-}" = "--fix" ]; then
  clang-format -i "${files[@]}"
  echo "formatted ${#files[@]} files"
  exit 0
fi
bad=()
for f in "${files[@]}"; do
  clang-format --dry-run -Werror "$f" > /dev/null 2>&1 || bad+=("$f")
done
if ((${#bad[@]})); then
  printf 'not formatted (scripts/check_format.sh --fix): %s\n' "${bad[@]}"
  exit 1
fi
echo "all ${#files[@]} C++ files formatted ($(clang-format --version))"
