#!/bin/sh
# Regenerate the screenshots of docs/artist-guide.md (docs/images/addon-*.png).
#
#   scripts/addon_screenshots.sh [--out DIR]
#
# Runs Blender (3.4+, `blender` on PATH or $BLENDER) in a virtual X server,
# because screenshots need a window.  Needs xvfb-run, which is only for
# regenerating the docs and is not installed by scripts/install-deps.sh:
#   apt-get install xvfb
# Takes about half a minute; writes only the PNGs.
set -eu
cd "$(dirname "$0")/.."
BLENDER=${BLENDER:-blender}
if ! command -v xvfb-run >/dev/null 2>&1; then
    echo "addon_screenshots.sh: xvfb-run not found (apt-get install xvfb)" >&2
    exit 1
fi
# the native module of the build (the Render preview panel), unless given
if [ -z "${SYNTHPIPE_NATIVE_DIR:-}" ] && [ -d build/python ]; then
    SYNTHPIPE_NATIVE_DIR=$PWD/build/python
    export SYNTHPIPE_NATIVE_DIR
fi
exec xvfb-run -a -s "-screen 0 1600x1000x24" \
    "$BLENDER" --factory-startup --enable-event-simulate --window-geometry 0 0 1600 1000 \
    --python-exit-code 1 -P scripts/addon_screenshots.py -- "$@"
