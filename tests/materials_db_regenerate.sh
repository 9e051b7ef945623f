#!/bin/sh
# ctest materials_db_regenerate (tests/blender.cmake): the committed
# materials_db/ is exactly what scripts/gen_materials_db.py exports.
#
#   tests/materials_db_regenerate.sh BLENDER SYNTHPIPE WORKDIR
#
# Regenerates the database into WORKDIR/materials_db (a fresh folder), checked
# with `synthpipe check`, and compares it byte for byte with the committed
# folder (README.md, the one hand-written file, left out); then runs the
# generator again on the fresh folder, which must find it up to date (the
# export rewrites nothing).  A difference means that materials_db/ or the
# script was edited without the other: run scripts/gen_materials_db.sh and
# commit the result.
set -eu
blender=$1
cli=$2
work=$3
src=$(cd "$(dirname "$0")/.." && pwd)
out=$work/materials_db
rm -rf "$work"
mkdir -p "$work"
"$blender" -b --factory-startup --python-exit-code 1 -P "$src/scripts/gen_materials_db.py" -- \
    --out "$out" --synthpipe "$cli" --quiet
if ! diff -r -x README.md "$src/materials_db" "$out"; then
    echo "materials_db_regenerate: materials_db/ differs from what scripts/gen_materials_db.py" \
         "exports (above); regenerate it with scripts/gen_materials_db.sh" >&2
    exit 1
fi
again=$("$blender" -b --factory-startup --python-exit-code 1 \
    -P "$src/scripts/gen_materials_db.py" -- --out "$out" --synthpipe "$cli")
printf '%s\n' "$again"
case $again in
    *"up to date (nothing written)"*) ;;
    *) echo "materials_db_regenerate: a second run rewrote files" >&2; exit 1 ;;
esac
echo "materials_db_regenerate: materials_db/ is byte-identical to a fresh export"
