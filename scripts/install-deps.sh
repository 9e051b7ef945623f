#!/usr/bin/env bash
# Install the Debian 12 packages that synthpipe needs to build, test and run.
#
# Idempotent: when every package is already installed it prints nothing and
# exits 0 (as any user).  Otherwise it must run as root; it runs
# `apt-get update` once and installs only what is missing.  Any failure is
# reported on stderr and gives a non-zero exit status.
set -euo pipefail

packages=(
    # build and test
    build-essential cmake pkg-config git
    libxml2-dev libxml2-utils libcmocka-dev
    # reading a background photo's COCO labels (native/src/io/coco_read.c)
    libjansson-dev
    # glibc locale sources: tests/locale.cmake generates de_DE.UTF-8 (a comma
    # as decimal point) for the locale-independence test
    locales
    # Python: reference implementations in the tests, table generators
    python3 python3-numpy python3-scipy
    # the _synthpipe module (native/python) for Blender's Python, and its
    # tests reading the command line's EXR files
    python3-dev python3-openimageio
    # OpenCV, the oracle of the lens models of the image processing stage
    # (tests/post_opencv.py: cv2.projectPoints, cv2.fisheye, cv2.undistort)
    python3-opencv
    # CC0 studio-light HDRIs used by the bundled database
    blender-data
    # settling placed objects (<place settle="true">): the Open Dynamics
    # Engine, double precision (native/src/dataset/settle.c; optional with
    # -DSP_WITH_ODE=OFF)
    libode-dev
    # the renderer (upcoming): ray tracing kernels, EXR passes, image I/O
    libembree-dev libopenexr-dev libopenimageio-dev openimageio-tools
    # the labels of the effects gallery (scripts/gen_effects_gallery.py)
    fonts-dejavu-core
    # the fuzzing harnesses of tests/fuzz (libFuzzer and its sanitizer
    # runtimes come with Debian's clang)
    clang
    # the Cycles agreement check (tests/cycles.cmake, docs/cycles-agreement.md):
    # Blender 3.4 renders the reference images with Cycles
    blender
    # a single-node Slurm cluster that tests/slurm.cmake starts and stops
    # itself (scripts/slurm/local-cluster.sh, docs/cluster.md)
    slurm-wlm munge
    # the Kubernetes manifests' check (tests/kubernetes/manifests.py)
    python3-yaml
    # the dataset report (synthpipe report, docs/report.md): plots with
    # matplotlib, the report's test opens the page in headless Chromium
    python3-matplotlib chromium
    # the training loaders (native/python/synthpipe/torch.py, docs/training.md)
    # and the example detector of their smoke test
    python3-torch python3-torchvision
)

die() { printf 'install-deps: error: %s\n' "$*" >&2; exit 1; }

missing=()
for pkg in "${packages[@]}"; do
    status=$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)
    if [[ "$status" != "install ok installed" ]]; then
        missing+=("$pkg")
    fi
done

((${#missing[@]} == 0)) && exit 0

if ((EUID != 0)); then
    die "missing packages: ${missing[*]}; run $0 as root (or: apt-get install ${missing[*]})"
fi

command -v apt-get >/dev/null 2>&1 || die "apt-get not found; this script targets Debian 12"

echo "install-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
log=$(mktemp "${TMPDIR:-/tmp}/synthpipe-install-deps.XXXXXX")
trap 'rm -f "$log"' EXIT

if ! apt-get update -q >"$log" 2>&1; then
    cat "$log" >&2
    die "apt-get update failed"
fi
if ! apt-get install -y -q --no-install-recommends "${missing[@]}" >"$log" 2>&1; then
    cat "$log" >&2
    die "apt-get install failed for: ${missing[*]}"
fi

# Verify: apt-get may succeed yet leave a package unconfigured.
still=()
for pkg in "${missing[@]}"; do
    status=$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)
    [[ "$status" == "install ok installed" ]] || still+=("$pkg")
done
((${#still[@]} == 0)) || die "still not installed after apt-get: ${still[*]}"
echo "install-deps: done" >&2
