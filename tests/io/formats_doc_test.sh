#!/usr/bin/env bash
# docs/formats.md's "formats" section is exactly what `uavsec info --formats` prints from the
# declared tables (src/uavsec/io/formats.cc), and the Python reader's
# analysis/uavsec_analysis/formats.json what `uavsec info --formats --json` prints. To update them:
# replace the lines between the page's markers with the first output, and the JSON file with the
# second.
set -euo pipefail
cli=$1
page=$2/docs/formats.md
section=$(sed -n '/^<!-- formats: uavsec info --formats -->$/,/^<!-- \/formats -->$/p' "$page" |
          sed '1d;$d')
if [[ -z "$section" ]]; then
  echo "docs/formats.md has no '<!-- formats: uavsec info --formats -->' ... '<!-- /formats -->' section"
  exit 1
fi
if ! diff <(printf '%s\n' "$section") <("$cli" info --formats); then
  echo "docs/formats.md's format tables differ from 'uavsec info --formats' (above: < page, > declared)"
  exit 1
fi
json=$2/analysis/uavsec_analysis/formats.json
if ! diff "$json" <("$cli" info --formats --json) >/dev/null; then
  echo "$json differs from 'uavsec info --formats --json'"
  exit 1
fi
echo "docs/formats.md's format tables and the Python reader's formats.json: as declared"
