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
