#!/usr/bin/env bash
# Fuzz the readers longer than the ctests of scripts/test.sh do.
#
#   scripts/fuzz.sh [SECONDS] [NAME...]
#
# Builds build-fuzz/ with clang, libFuzzer, ASan and UBSan (-DSP_FUZZ=ON) and
# runs each harness of tests/fuzz (scenario, database, scene, mesh; all by
# default) for SECONDS (default 600) on its seed corpus tests/fuzz/corpus/NAME.
# New inputs go to build-fuzz/fuzz-corpus/NAME; a crash, leak, sanitizer
# report or an input slower than 10 s stops that harness, is kept as
# build-fuzz/fuzz-artifacts/NAME-*, and makes the script exit 1.  Add a fixed
# finding to tests/fuzz/corpus/NAME as its regression input.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

seconds=${1:-600}
shift || true
names=("$@")
((${#names[@]})) || names=(scenario database scene mesh)

bash scripts/build.sh --target fuzzers build-fuzz -DCMAKE_C_COMPILER=clang \
    -DCMAKE_CXX_COMPILER=clang++ -DSP_FUZZ=ON -DSP_BUILD_BENCH=OFF -DSP_BUILD_TESTS=OFF

failed=0
for name in "${names[@]}"; do
    printf '\n==> fuzz.sh: %s for %s s\n' "$name" "$seconds"
    mkdir -p "build-fuzz/fuzz-corpus/$name" build-fuzz/fuzz-artifacts
    if ! ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
        "build-fuzz/tests/fuzz/fuzz_$name" -max_total_time="$seconds" -timeout=10 \
        -rss_limit_mb=2560 -dict=tests/fuzz/synthpipe.dict -print_final_stats=1 \
        -artifact_prefix="build-fuzz/fuzz-artifacts/$name-" \
        "build-fuzz/fuzz-corpus/$name" "tests/fuzz/corpus/$name"; then
        printf 'fuzz.sh: %s FOUND a problem: build-fuzz/fuzz-artifacts/%s-*\n' "$name" "$name" >&2
        failed=1
    fi
done
exit "$failed"
