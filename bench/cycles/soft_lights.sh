#!/usr/bin/env bash
# The soft-light pass of the graph library's Cycles agreement (docs/cycles-agreement.md, "Fifth
# pass: the soft-light variant"): exports the add-on's test library with the agreement models
# and the soft-light scenarios (scripts/gen_graph_materials.py --agreement --lighting soft
# --image 48x36: a 20 deg sun and a 1.5 m area fill light instead of the 0.53 deg sun and the
# 0.1 m point light) into a scratch folder, then compares each named material with Cycles
# through bench/cycles/compare.py --expected (synthpipe and Cycles with seeds 0 and 1: rel_mad,
# noise floor, bias, and the noise-free estimate), one render at a time, under nice -n 5.
# Prints compare.py's lines; about 2 - 4 minutes per material at 4096 spp on 2 cores.
#
#   bench/cycles/soft_lights.sh [--build DIR] [--spp N] [--pictures DIR] [MATERIAL ...]
#
# MATERIAL: library material ids (default: chrome_sharp glass_clear glass_tinted gold marble).
# --pictures DIR: instead of the measurement, write the side-by-side pictures
# DIR/cycles-MATERIAL-soft.png (256 x 192, compare.py --pictures) at --spp (default 1024 then).
# Exit status: compare.py's (0 every material within 3 %), 2 for a bad command line.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=$root/build
spp=
pictures=
mats=()
while (($#)); do
    case $1 in
        --build) build=${2:?--build needs a folder}; shift 2 ;;
        --spp) spp=${2:?--spp needs a number}; shift 2 ;;
        --pictures) pictures=${2:?--pictures needs a folder}; shift 2 ;;
        -h|--help) sed -n '2,16p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
        -*) echo "soft_lights.sh: unknown option $1" >&2; exit 2 ;;
        *) mats+=("$1"); shift ;;
    esac
done
if [[ -n $spp && ! $spp =~ ^[1-9][0-9]*$ ]]; then
    echo "soft_lights.sh: --spp must be a positive integer, not '$spp'" >&2
    exit 2
fi
spp=${spp:-$([[ -n $pictures ]] && echo 1024 || echo 4096)}
((${#mats[@]})) || mats=(chrome_sharp glass_clear glass_tinted gold marble)
for tool in "$build/synthpipe" "$build/tests/prim_dump"; do
    [[ -x $tool ]] || { echo "soft_lights.sh: $tool: not built (scripts/build.sh)" >&2; exit 2; }
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
nice -n 5 blender -b --factory-startup --python-exit-code 1 \
    -P "$root/scripts/gen_graph_materials.py" -- --out "$work/db" --agreement \
    --lighting soft --image 48x36 --synthpipe "$build/synthpipe" > "$work/gen.log" 2>&1 ||
    { cat "$work/gen.log" >&2; exit 1; }
scenes=()
for m in "${mats[@]}"; do
    f="$work/db.scenarios/$m-soft.xml"
    [[ -f $f ]] || { echo "soft_lights.sh: no library material '$m'" >&2; exit 2; }
    scenes+=(--scene "$f")
done
if [[ -n $pictures ]]; then
    mode=(--pictures "$pictures")
else
    mode=(--expected)
fi
nice -n 5 /usr/bin/python3 "$root/bench/cycles/compare.py" "${scenes[@]}" --db "$work/db" \
    --synthpipe "$build/synthpipe" --prim-dump "$build/tests/prim_dump" --threads 2 \
    --spp "$spp" "${mode[@]}" --work "$work/compare"
