#!/usr/bin/env bash
# Rewrites each committed fixture NAME.h5 from NAME.ini (tiny, robust) with the given (default:
# the build's) uavsec binary, in seconds.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cli=${1:-$here/../../../build/apps/uavsec}
run=$(mktemp -d)
trap 'rm -rf "$run"' EXIT
for name in tiny robust; do
  "$cli" campaign run "$here/$name.ini" --out "$run/$name" --threads 2 --quiet
  "$cli" campaign merge "$run/$name" --out "$run/$name.h5" --quiet
  mv "$run/$name.h5" "$here/$name.h5"
done
