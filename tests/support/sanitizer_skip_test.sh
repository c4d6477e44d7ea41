#!/usr/bin/env bash
# tests/sanitizer_skip.txt names only tests this build has: a renamed or removed test would
# otherwise leave a stale line, and the sanitizer run would silently run what the list meant to skip.
# usage: sanitizer_skip_test.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
source_dir=$1 build_dir=$2
list=$source_dir/tests/sanitizer_skip.txt
known=$(ctest --test-dir "$build_dir" -N | sed -nE 's/^ *Test +#[0-9]+: (.*)$/\1/p' | sed -E 's/  # GetParam\(\) = .*$//')
status=0 count=0
while IFS=$'\t' read -r name seconds; do
  [[ -z $name || $name == \#* ]] && continue
  count=$((count + 1))
  if ! grep -qxF -- "$name" <<<"$known"; then
    echo "tests/sanitizer_skip.txt: '$name' is not a test of this build (rerun scripts/select-sanitizer-tests)"
    status=1
  fi
  if ! [[ $seconds =~ ^[0-9]+(\.[0-9]+)?$ ]]; then
    echo "tests/sanitizer_skip.txt: '$name' has no time ('$seconds')"
    status=1
  fi
done <"$list"
echo "$count skipped tests checked"
exit "$status"
