#!/usr/bin/env bash
# Every tracked C++ file is clang-format clean (.clang-format, clang-format 14 as Debian 12 ships).
set -euo pipefail
cd "$(dirname "$0")/.."
clang_format=${CLANG_FORMAT:-clang-format-14}
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' ':!:fuzz/corpus/*')
"$clang_format" --dry-run -Werror "${files[@]}"
echo "check-format: ${#files[@]} files clean ($("$clang_format" --version))"
