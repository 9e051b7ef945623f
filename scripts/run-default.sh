#!/usr/bin/env bash
# The main job on the bundled default: build synthpipe, validate the bundled
# database and scenarios/default.xml, and run the scenario into the dataset
# folder out/default/ (synthpipe run: scene descriptions, renders, labels,
# COCO, the manifest dataset.json).
#
# On a fresh Debian 12 run it as root (scripts/install-deps.sh installs what
# is missing).  Exits non-zero at the first step that fails and names it.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

db=materials_db
scenario=scenarios/default.xml
out=out/default

step() {
    local name=$1
    shift
    printf '==> run-default.sh: %s\n' "$name"
    local rc=0
    "$@" || rc=$?
    if ((rc != 0)); then
        printf 'run-default.sh: FAILED at step "%s" (exit status %d)\n' "$name" "$rc" >&2
        exit "$rc"
    fi
}

step "install dependencies" bash scripts/install-deps.sh
# The same configuration as scripts/test.sh's build/, so the two share it.
step "build (build/)" bash scripts/build.sh --target synthpipe_cli build \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSP_WERROR=ON
step "check $db and $scenario" build/synthpipe check --db "$db" --scenario "$scenario"
# One command from scenario to dataset: sample, render, post, annotate every
# split and variant into $out (docs/format-dataset.md).  Run again, it
# resumes: finished frames are checked and kept, the rest rendered.
step "run $scenario into $out" build/synthpipe run "$scenario" --db "$db" --out "$out"
frames=$(find "$out" -type f -name '*.sha256' | wc -l)
echo "dataset: $out ($frames frames: per frame the scene .xml, .exr passes, .png, _instance.png, _class.png, .json, _coco.json; per split coco_instances.json; dataset.json)"
