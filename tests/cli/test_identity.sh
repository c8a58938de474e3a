#!/bin/bash
# The byte-identity check (tests/identity/run): every subcommand's outputs on
# the fixed corpus hash as recorded in tests/identity/hashes.txt.
set -euo pipefail
: "${GEO:?}" "${GEO_SOURCE_DIR:?}"
exec bash "$GEO_SOURCE_DIR/tests/identity/run" "$GEO"
