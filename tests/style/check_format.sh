#!/bin/sh
# check_format.sh SOURCE: every C++ file of the project is as clang-format (the project's
# .clang-format) writes it; lists the files that are not and fails.
set -eu
cd "$1"
command -v clang-format >/dev/null || { echo "check_format.sh: clang-format is not installed (scripts/install-deps.sh)" >&2; exit 1; }
files=$(find libturbo tools tests -name '*.h' -o -name '*.cpp' | grep -v '/corpus/' | sort)
bad=0
for f in $files; do
    if ! clang-format --dry-run --Werror "$f" 2>/dev/null; then
        echo "$f: not formatted (clang-format -i $f)"
        bad=$((bad + 1))
    fi
done
echo "check_format.sh: $(echo "$files" | wc -l) files, $bad not formatted"
[ "$bad" -eq 0 ]
