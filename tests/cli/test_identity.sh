#!/bin/bash
# The byte-identity check (tests/identity/run): every subcommand's outputs on
# the fixed corpus hash as recorded in tests/identity/hashes.txt.
set -euo pipefail
: "${GEO:?}" "${GEO_SOURCE_DIR:?}"
if [ "${GEO_TEST_ALL_BACKENDS:-1}" != 1 ]; then
    echo "skipped: the recorded hashes need a build with every backend and the renderer"
    exit 77
fi
exec bash "$GEO_SOURCE_DIR/tests/identity/run" "$GEO"
