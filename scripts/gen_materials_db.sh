#!/bin/sh
# Regenerate the bundled database materials_db/ with Blender and the add-on.
#
#   scripts/gen_materials_db.sh [--out DIR] [--synthpipe PATH | --no-check] [--save-blend FILE]
#
# Runs scripts/gen_materials_db.py in Blender (3.4+, `blender` on PATH or
# $BLENDER) in the background.  Default --out: materials_db (the export is
# incremental: unchanged files are not rewritten).  The export is checked with
# `synthpipe check` (--synthpipe PATH, else $SYNTHPIPE_CLI, synthpipe on PATH,
# build/synthpipe).  Reproducible: the same script gives byte-identical files
# (ctest -R materials_db_regenerate).
set -eu
cd "$(dirname "$0")/.."
BLENDER=${BLENDER:-blender}
case " $* " in
    *" --out "*) ;;
    *) set -- --out materials_db "$@" ;;
esac
exec "$BLENDER" -b --factory-startup --python-exit-code 1 -P scripts/gen_materials_db.py -- "$@"
