#!/usr/bin/env bash
# Fails when a C++ source differs from clang-format's output (.clang-format: Google base,
# 4-space indent, 100 columns). Fix with: make format
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format >/dev/null || { echo "clang-format is not installed (scripts/install-deps.sh installs it)"; exit 1; }
bad=()
while IFS= read -r f; do
  clang-format --dry-run -Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done < <(git ls-files '*.cpp' '*.h' 2>/dev/null || find renderer materials tools tests -name '*.cpp' -o -name '*.h')
if [ ${#bad[@]} -gt 0 ]; then
  printf 'not clang-formatted (run make format):\n'; printf '  %s\n' "${bad[@]}"; exit 1
fi
echo "all sources clang-formatted"
