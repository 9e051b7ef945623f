#!/usr/bin/env bash
# Multiscatter GGX against Cycles (docs/cycles-agreement.md, "Multiscatter GGX"): a ball of each
# Multiscatter closure (tests/fixtures/graph_db/materials/ms_*.xml; and ggx_glass_r06, the r 0.6
# glass ball with distribution GGX) on a checker floor under the gradient sky HDRI, 48 x 36,
# rendered by synthpipe and by Cycles (seeds 0 and 1 for the noise floor) through
# bench/cycles/compare.py.  Prints one line per scene; about 1 - 4 minutes per
# scene on 2 cores.  The scenes that run in under a minute at 512 spp are also ctest tests
# (tests/cycles/graph/*.xml, label cycles); the glass scenes here run at 2048 spp.
#
#   bench/cycles/multiscatter.sh [BUILD_DIR]      (default: build)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=${1:-$root/build}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run() { # scene spp
    nice -n 5 /usr/bin/python3 "$root/bench/cycles/compare.py" --scene "$1" \
        --db "$root/tests/fixtures/graph_db" --synthpipe "$build/synthpipe" \
        --prim-dump "$build/tests/prim_dump" --threads 2 --spp "$2" --noise-floor \
        --work "$work" | tail -1 || true
}
for s in ms_glossy_r03 ms_glossy_r08 ms_aniso ms_principled_metal; do
    run "$root/tests/cycles/graph/$s.xml" 1024
done
for s in ggx_glass_r06 ms_glass_r02 ms_glass_r06 ms_principled_glass; do
    f="$root/tests/cycles/graph/$s.xml"
    [[ -f $f ]] || f="$root/bench/cycles/multiscatter/$s.xml"
    run "$f" 2048
done
