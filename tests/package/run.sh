#!/usr/bin/env bash
# The package tests (tests/package.cmake):
#
#   run.sh install        SRC BUILD WORK   cmake --install BUILD --prefix WORK/prefix
#   run.sh find_package   SRC BUILD WORK   a C project with find_package(synthpipe)
#   run.sh dataset_only   SRC BUILD WORK   find_package(synthpipe COMPONENTS dataset):
#                                          synthpipe::dataset links without the
#                                          renderer's libraries
#   run.sh pkg_config     SRC BUILD WORK   cc $(pkg-config --cflags --libs synthpipe[-dataset])
#   run.sh add_subdirectory SRC BUILD WORK the source tree inside a C project
#
# Each builds tests/package/consumer.c and/or dataset_consumer.c and runs
# them on the bundled database; any failure exits non-zero with the reason.
set -euo pipefail
mode=$1 src=$2 build=$3 work=$4
here=$src/tests/package
db=$src/materials_db
scenario=$src/scenarios/default.xml
prefix=$work/prefix
die() { echo "package $mode: $*" >&2; exit 1; }

# The renderer's libraries must not be in a data-side link.
no_renderer_libs() {   # WHAT TEXT
    if grep -Eiq 'embree|OpenImageIO|OpenEXR|libtbb' <<<"$2"; then
        die "$1 names a renderer library: $2"
    fi
}

run_consumers() {      # DIR [dataset-only]
    "$1/dataset_consumer" "$db" "$scenario" "$1/out"
    if [[ ${2:-} != dataset-only ]]; then
        "$1/consumer" "$db" "$scenario"
    fi
}

case $mode in
install)
    rm -rf "$prefix"
    cmake --install "$build" --prefix "$prefix" >/dev/null
    for f in lib/libsynthpipe_dataset.a lib/libsynthpipe_render.a \
             include/synthpipe/scene.h include/synthpipe/version.h \
             lib/cmake/synthpipe/synthpipeConfig.cmake \
             lib/cmake/synthpipe/synthpipeConfigVersion.cmake \
             lib/cmake/synthpipe/synthpipeTargets.cmake \
             lib/pkgconfig/synthpipe.pc lib/pkgconfig/synthpipe-dataset.pc bin/synthpipe; do
        [[ -e $prefix/$f ]] || die "not installed: $f"
    done
    # no private header is installed
    if ls "$prefix/include/synthpipe" | grep -Ev '^[a-z_]+\.h$'; then die "odd header names"; fi
    for h in "$prefix"/include/synthpipe/*.h; do
        [[ -e $src/native/include/synthpipe/$(basename "$h") || $(basename "$h") == version.h ]] ||
            die "installed header $h is not public"
    done
    echo "installed into $prefix"
    ;;
find_package)
    rm -rf "$work/fp"
    cmake -S "$here" -B "$work/fp" -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
    cmake --build "$work/fp" -j2 >/dev/null
    run_consumers "$work/fp"
    ;;
dataset_only)
    rm -rf "$work/ds"
    cmake -S "$here" -B "$work/ds" -DCMAKE_PREFIX_PATH="$prefix" -DDATASET_ONLY=ON >/dev/null
    # the renderer's dependencies were not even looked for
    no_renderer_libs "the CMake cache of a dataset-only consumer" \
        "$(grep -E '^(embree|OIIO|SP_OPENEXR)' "$work/ds/CMakeCache.txt" || true)"
    cmake --build "$work/ds" -j2 >/dev/null
    link=$(cat "$work/ds/CMakeFiles/dataset_consumer.dir/link.txt")
    no_renderer_libs "the link line of dataset_consumer" "$link"
    grep -q synthpipe_dataset <<<"$link" || die "dataset_consumer does not link the data library: $link"
    no_renderer_libs "ldd dataset_consumer" "$(ldd "$work/ds/dataset_consumer")"
    run_consumers "$work/ds" dataset-only
    echo "link line: $link"
    ;;
pkg_config)
    rm -rf "$work/pc"
    mkdir -p "$work/pc"
    export PKG_CONFIG_PATH=$prefix/lib/pkgconfig
    [[ $(pkg-config --modversion synthpipe) == "$(pkg-config --modversion synthpipe-dataset)" ]] ||
        die "versions differ"
    dflags=$(pkg-config --cflags --libs synthpipe-dataset)
    no_renderer_libs "pkg-config synthpipe-dataset" "$dflags"
    # shellcheck disable=SC2086
    cc -std=c11 -Wall -Werror "$here/dataset_consumer.c" -o "$work/pc/dataset_consumer" $dflags
    # shellcheck disable=SC2086
    cc -std=c11 -Wall -Werror "$here/consumer.c" -o "$work/pc/consumer" \
        $(pkg-config --cflags --libs synthpipe)
    no_renderer_libs "ldd dataset_consumer" "$(ldd "$work/pc/dataset_consumer")"
    run_consumers "$work/pc"
    echo "pkg-config --libs synthpipe-dataset: $dflags"
    ;;
add_subdirectory)
    rm -rf "$work/sub"
    cmake -S "$here" -B "$work/sub" -DSYNTHPIPE_SOURCE_DIR="$src" >/dev/null
    cmake --build "$work/sub" -j2 >/dev/null
    # synthpipe's own tests and programs are not part of the consumer's build
    [[ ! -e $work/sub/synthpipe/tests ]] || die "synthpipe's tests were configured"
    run_consumers "$work/sub"
    ;;
*)
    die "unknown mode"
    ;;
esac
