#!/usr/bin/env bash
# nonroot_build_test.sh SOURCE_DIR
# scripts/build as an unprivileged user (nobody, when the suite runs as root) on a copy of the
# tree: with every dependency present it checks and configures without ever calling apt-get or
# sudo (shims on PATH that fail the test); with one missing (CMake told to ignore Ceres) it lists
# it and exits 1, still without apt. As root, a missing dependency makes it run
# scripts/install-deps (a shim here). Exit 77 (skipped) when no unprivileged user exists.
set -euo pipefail
source_dir=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
chmod 755 "$tmp"

as_user=()
if [[ $(id -u) -eq 0 ]]; then
  if ! id nobody >/dev/null 2>&1; then
    echo "SKIP: running as root and there is no user 'nobody' to build as"
    exit 77
  fi
  if ! command -v setpriv >/dev/null; then
    echo "SKIP: running as root and setpriv (util-linux) is missing"
    exit 77
  fi
  as_user=(setpriv --reuid=nobody --regid="$(id -g nobody)" --clear-groups --)
fi

# The tree without its build directories and git metadata.
mkdir "$tmp/src" "$tmp/shim" "$tmp/home"
tar -C "$source_dir" --exclude=./build --exclude='./build-*' --exclude=./.git --exclude=./results \
  -cf - . | tar -C "$tmp/src" -xf -
for tool in apt-get apt sudo; do
  printf '#!/bin/sh\necho "%s $*" >>"%s/called"\nexit 1\n' "$tool" "$tmp" >"$tmp/shim/$tool"
  chmod 755 "$tmp/shim/$tool"
done
chown -R "$(id -u nobody 2>/dev/null || id -u)" "$tmp/home" "$tmp/src" 2>/dev/null || true
chmod 777 "$tmp"
run() {  # run WHO SCRIPT_ARGS...: scripts/build of the copy; its stderr in $tmp/err
  local who=$1
  shift
  local prefix=()
  [[ $who == user ]] && prefix=("${as_user[@]}")
  "${prefix[@]}" env PATH="$tmp/shim:$PATH" HOME="$tmp/home" UAVSEC_BUILD_DIR="$tmp/build" \
    "$tmp/src/scripts/build" "$@" >/dev/null 2>"$tmp/err"
}
fail() {
  echo "FAIL: $*" >&2
  cat "$tmp/err" >&2
  exit 1
}

cd "$tmp"
# Ninja generates faster than Makefiles (the check is the same).
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
run user --configure ${generator[@]+"${generator[@]}"} || fail "scripts/build --configure as $(${as_user[@]+"${as_user[@]}"} id -un)"
[[ -f $tmp/build/CMakeCache.txt && ( -f $tmp/build/Makefile || -f $tmp/build/build.ninja ) ]] || fail "no configured build"
grep -q '^UAVSEC_CHECK_DEPENDENCIES:BOOL=OFF' "$tmp/build/CMakeCache.txt" || fail "left in check mode"
[[ ! -e $tmp/called ]] || fail "called $(cat "$tmp/called")"

status=0
run user --check -DCMAKE_DISABLE_FIND_PACKAGE_Ceres=TRUE || status=$?
[[ $status -eq 1 ]] || fail "a missing Ceres: exit $status, expected 1"
grep -q '^  Ceres >= 2.1 ' "$tmp/err" || fail "Ceres is not listed as missing"
grep -q 'CMAKE_PREFIX_PATH' "$tmp/err" || fail "no hint how to point CMake at it"
[[ ! -e $tmp/called ]] || fail "called $(cat "$tmp/called")"

if [[ $(id -u) -eq 0 ]]; then
  printf '#!/bin/sh\necho "install-deps" >>"%s/installed"\n' "$tmp" >"$tmp/src/scripts/install-deps"
  status=0
  run root --check -DCMAKE_DISABLE_FIND_PACKAGE_Ceres=TRUE || status=$?
  [[ $status -eq 1 && $(cat "$tmp/installed") == install-deps ]] ||
    fail "as root with Ceres missing: exit $status, install-deps run: $(cat "$tmp/installed" 2>/dev/null)"
fi
echo "ok: scripts/build as $(${as_user[@]+"${as_user[@]}"} id -un) never called apt"
