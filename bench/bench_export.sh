#!/bin/sh
# Export time of the Blender add-on (bench/bench_export.py; bench/README.md).
#
#   bench/bench_export.sh [--synthpipe PATH] [--quick] [--work DIR]
#
# Runs Blender (3.4+, `blender` on PATH or $BLENDER) in the background.
# Prints figures; never a test.
set -eu
cd "$(dirname "$0")/.."
BLENDER=${BLENDER:-blender}
exec "$BLENDER" -b --factory-startup --python-exit-code 1 -P bench/bench_export.py -- "$@"
