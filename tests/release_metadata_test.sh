#!/usr/bin/env bash
# The version is written in the places a user reads; they must agree: CMakeLists.txt (compiled
# into `uavsec --version` and every file's provenance), CHANGELOG.md's newest entry, CITATION.cff,
# the Python package's pyproject.toml and __version__.
set -euo pipefail
cli=$1 source=$2
fail() { echo "release_metadata: $*" >&2; exit 1; }
cmake_version=$(sed -n 's/^project(uavsec VERSION \([0-9.]*\).*/\1/p' "$source/CMakeLists.txt")
cli_version=$("$cli" --version | awk '{print $2}')
changelog_version=$(sed -n 's/^## \([0-9][0-9.]*\) .*/\1/p' "$source/CHANGELOG.md" | head -n 1)
citation_version=$(sed -n 's/^version: \(.*\)$/\1/p' "$source/CITATION.cff")
python_version=$(sed -n 's/^version = "\(.*\)"$/\1/p' "$source/analysis/pyproject.toml")
package_version=$(sed -n 's/^__version__ = "\(.*\)"$/\1/p' "$source/analysis/uavsec_analysis/__init__.py")
[[ -n $cmake_version ]] || fail "no version in CMakeLists.txt"
[[ $cli_version == "$cmake_version" ]] || fail "uavsec --version says $cli_version, CMakeLists.txt $cmake_version"
[[ $changelog_version == "$cmake_version" ]] || fail "CHANGELOG.md's newest entry is $changelog_version, CMakeLists.txt $cmake_version"
[[ $citation_version == "$cmake_version" ]] || fail "CITATION.cff says $citation_version, CMakeLists.txt $cmake_version"
[[ $python_version == "$cmake_version" ]] || fail "analysis/pyproject.toml says $python_version, CMakeLists.txt $cmake_version"
[[ $package_version == "$cmake_version" ]] || fail "uavsec_analysis.__version__ is $package_version, CMakeLists.txt $cmake_version"
grep -q "BSD 3-Clause License" "$source/LICENSE" || fail "LICENSE is not the BSD-3-Clause text"
grep -q "^license: BSD-3-Clause" "$source/CITATION.cff" || fail "CITATION.cff does not name the licence"
echo "release_metadata: version $cmake_version everywhere"
