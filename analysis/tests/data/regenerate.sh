#!/usr/bin/env bash
# Rewrites tiny.h5 from tiny.ini with the given (default: the build's) uavsec binary, in seconds.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cli=${1:-$here/../../../build/apps/uavsec}
run=$(mktemp -d)
trap 'rm -rf "$run"' EXIT
"$cli" campaign run "$here/tiny.ini" --out "$run/tiny" --threads 2 --quiet
"$cli" campaign merge "$run/tiny" --out "$run/tiny.h5" --quiet
mv "$run/tiny.h5" "$here/tiny.h5"
