#!/usr/bin/env bash
# downstream_test.sh BUILD_DIR SOURCE_DIR VERSION
# Installs BUILD_DIR into a temporary prefix, then builds and runs tests/downstream against the
# installed package only; also runs the installed CLI and its bash completion and imports the
# installed Python reader.
set -euo pipefail
build_dir=$1
source_dir=$2
version=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

cmake --install "$build_dir" --prefix "$tmp/prefix" >/dev/null
# The installed headers are the declared public ones, and include no header that is not installed
# (internals and test hooks stay in src/).
installed=$(cd "$tmp/prefix/include" && find uavsec -type f | sort)
declared=$(grep -v '^#' "$source_dir/tests/downstream/public_headers.txt" | sort)
if [[ $installed != "$declared" ]]; then
  echo "installed headers differ from tests/downstream/public_headers.txt:" >&2
  diff <(echo "$declared") <(echo "$installed") >&2 || true
  exit 1
fi
for header in $installed; do
  for included in $(sed -n 's/^#include "\(uavsec\/[^"]*\)".*/\1/p' "$tmp/prefix/include/$header"); do
    if [[ ! -f $tmp/prefix/include/$included ]]; then
      echo "installed $header includes $included, which is not installed" >&2
      exit 1
    fi
  done
done
cmake -S "$source_dir/tests/downstream" -B "$tmp/build" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$tmp/prefix" -DUAVSEC_VERSION="$version" >/dev/null
cmake --build "$tmp/build" >/dev/null
"$tmp/build/downstream"

"$tmp/prefix/bin/uavsec" --version
# The bash completion, where bash-completion finds it, completes the installed CLI.
completion="$tmp/prefix/share/bash-completion/completions/uavsec"
test -f "$completion"
bash -c 'source "$1"; COMP_WORDS=("$2" campaign me); COMP_CWORD=2; _uavsec; [[ ${COMPREPLY[*]} == merge ]]' \
  _ "$completion" "$tmp/prefix/bin/uavsec"
PYTHONPATH="$tmp/prefix/share/uavsec/python" /usr/bin/python3 -c \
  'import uavsec_analysis.reader, sys; sys.exit(0 if uavsec_analysis.reader.__file__.startswith(sys.argv[1]) else 1)' \
  "$tmp/prefix"
