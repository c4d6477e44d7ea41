#!/usr/bin/env bash
# layering_test.sh SOURCE_DIR
# The layers of the file code, from the bottom: durable/ (temporaries, publication, signals; no
# file format), h5/ (the storage layer: the only code that includes hdf5.h), io/ (the file formats)
# and campaign/. Fails, naming the line, when a file includes a header of a layer above its own or
# code outside src/uavsec/h5/ includes hdf5.h.
set -uo pipefail
cd "$1" || exit 1
status=0
# forbid DIRECTORIES PATTERN WHY: no file below DIRECTORIES has a line matching PATTERN.
forbid() {
  local found
  if found=$(grep -rnE --include='*.h' --include='*.cc' "$2" $1); then
    echo "$3:" >&2
    echo "$found" >&2
    status=1
  fi
}
forbid "src/uavsec/durable" '#include "uavsec/(h5|io|campaign)/' "durable/ includes a layer above it"
forbid "src/uavsec/h5 include/uavsec/h5" '#include "uavsec/(io|campaign)/' \
  "h5/ includes a layer above it"
forbid "src/uavsec/io include/uavsec/io" '#include "uavsec/campaign/' "io/ includes campaign/"
hdf5_users=$(grep -rlE --include='*.h' --include='*.cc' '#include <hdf5(_hl)?\.h>' src apps tests bench \
  include | grep -v '^src/uavsec/h5/')
if [[ -n $hdf5_users ]]; then
  echo "hdf5.h included outside src/uavsec/h5/:" >&2
  echo "$hdf5_users" >&2
  status=1
fi
exit $status
