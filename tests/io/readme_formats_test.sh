#!/usr/bin/env bash
# The README's "formats" section is exactly what `uavsec info --formats` prints from the declared
# tables (src/uavsec/io/formats.cc). To update it: replace the lines between the markers with
# that output.
set -euo pipefail
cli=$1
readme=$2/README.md
section=$(sed -n '/^<!-- formats: uavsec info --formats -->$/,/^<!-- \/formats -->$/p' "$readme" |
          sed '1d;$d')
if [[ -z "$section" ]]; then
  echo "README.md has no '<!-- formats: uavsec info --formats -->' ... '<!-- /formats -->' section"
  exit 1
fi
if ! diff <(printf '%s\n' "$section") <("$cli" info --formats); then
  echo "README.md's format tables differ from 'uavsec info --formats' (above: < README, > declared)"
  exit 1
fi
echo "README format tables: as declared"
