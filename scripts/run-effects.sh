#!/usr/bin/env bash
# Render the procedural-effects ablation example: a few frames of
# scenarios/effects-ablation.xml with its effects (out/effects/base-render/)
# and the same frames with every effect disabled (variant "clean",
# out/effects/clean-render/).  The two sets share every camera, pose,
# material and light: the images of a pair differ in the effects only.
#
#   scripts/run-effects.sh [FRAMES]      (default 4: samples 0 .. FRAMES-1)
#
# Also writes out/effects/ablation.png: one row per frame, with effects on the
# left and without on the right (oiiotool; docs/images/effects-ablation.png is
# this sheet for 3 frames).
#
# Like scripts/run-default.sh: builds synthpipe in build/, checks the inputs,
# exits non-zero at the first step that fails and names it.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

frames=${1:-4}
db=materials_db
scenario=scenarios/effects-ablation.xml
out=out/effects

step() {
    local name=$1
    shift
    printf '==> run-effects.sh: %s\n' "$name"
    local rc=0
    "$@" || rc=$?
    if ((rc != 0)); then
        printf 'run-effects.sh: FAILED at step "%s" (exit status %d)\n' "$name" "$rc" >&2
        exit "$rc"
    fi
}

step "install dependencies" bash scripts/install-deps.sh
step "build (build/)" bash scripts/build.sh --target synthpipe_cli build \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSP_WERROR=ON
step "check $db and $scenario" build/synthpipe check --db "$db" --scenario "$scenario"
mkdir -p "$out"
for variant in base clean; do
    args=()
    [[ $variant == base ]] || args=(--variant "$variant")
    rm -rf -- "$out/$variant" "$out/$variant-render"
    step "sample $variant (samples 0..$((frames - 1)))" build/synthpipe sample "$scenario" \
        --db "$db" --out "$out/$variant" --range "0:$frames" --quiet "${args[@]}"
    step "render $variant" build/synthpipe render "$out/$variant" --db "$db" \
        --out "$out/$variant-render" --quiet
done
pairs=()
for ((i = 0; i < frames; i++)); do
    name=$(printf 'scene_%08d.png' "$i")
    pairs+=("$out/base-render/$name" "$out/clean-render/$name")
done
step "contact sheet $out/ablation.png" oiiotool "${pairs[@]}" --mosaic:pad=4 "2x$frames" \
    -o "$out/ablation.png.tmp-$$.png"
mv -f -- "$out/ablation.png.tmp-$$.png" "$out/ablation.png"
echo "images: $out/base-render/ (with effects) and $out/clean-render/ (without), scene_NNNNNNNN.png;"
echo "side by side: $out/ablation.png"
