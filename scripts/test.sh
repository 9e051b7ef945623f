#!/usr/bin/env bash
# Run every test: install missing packages, build and test twice.
#
#   1. build/       -DSP_WERROR=ON                      ctest
#   2. build-asan/  -DSP_WERROR=ON -DSP_SANITIZE=ON     ctest under ASan+UBSan
#   3. build-fuzz/  clang -DSP_FUZZ=ON                  the libFuzzer harnesses
#      of tests/fuzz, each run for 20 s on its seed corpus (scripts/fuzz.sh
#      runs them longer)
#
# On a fresh Debian 12 run it as root (scripts/install-deps.sh installs what
# is missing).  Prints ctest's summaries; exits non-zero at the first stage
# that fails and names it.  This is also what CI runs (.ci/run).
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

stage() {
    local name=$1
    shift
    printf '\n==> test.sh: %s\n' "$name"
    local rc=0
    "$@" || rc=$?
    if ((rc != 0)); then
        printf '\ntest.sh: FAILED at stage "%s" (exit status %d)\n' "$name" "$rc" >&2
        exit "$rc"
    fi
}

stage "install dependencies" bash scripts/install-deps.sh

stage "build (build/)" bash scripts/build.sh build \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSP_WERROR=ON
stage "test (build/)" ctest --test-dir build --output-on-failure -j2 --no-tests=error

stage "build with sanitizers (build-asan/)" bash scripts/build.sh build-asan \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSP_WERROR=ON -DSP_SANITIZE=ON -DSP_BUILD_BENCH=OFF
stage "test with sanitizers (build-asan/)" env \
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure -j2 --no-tests=error

stage "build the fuzzers (build-fuzz/)" bash scripts/build.sh --target fuzzers build-fuzz \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DSP_FUZZ=ON \
    -DSP_BUILD_BENCH=OFF -DSP_BUILD_TESTS=OFF
stage "fuzz (build-fuzz/)" ctest --test-dir build-fuzz --output-on-failure -j2 -L fuzz \
    --no-tests=error
