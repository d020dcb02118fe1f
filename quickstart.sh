#!/bin/sh
# elsa quick start: set up a fresh Debian 12 machine, build, and run.
#   ./quickstart.sh        install what is missing, build, run the demo on
#                          built-in synthetic data (writes out/report.md)
#   ./quickstart.sh test   install what is missing, build, run the whole
#                          test suite (prints "N passed, N failed")
# Environment: BUILD (build folder, default build), OUT (demo output, out),
# ELSA_SKIP_APT=1 to skip the package check.
set -eu
cd "$(dirname "$0")"
BUILD=${BUILD:-build}
OUT=${OUT:-out}

# Debian packages elsa builds, tests and draws with.
PACKAGES="gcc g++ meson ninja-build pkg-config libopenmesh-dev libsuitesparse-dev \
libhdf5-dev hdf5-tools libcmocka-dev liblapacke-dev libopenblas-dev liblbfgs-dev \
libpng-dev libosmesa6-dev gnuplot-nox fonts-dejavu-core r-base-core r-cran-shapes"

install_packages() {
    [ "${ELSA_SKIP_APT:-0}" = 1 ] && return 0
    missing=""
    for p in $PACKAGES; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed" || missing="$missing $p"
    done
    [ -z "$missing" ] && return 0
    echo "quickstart: installing$missing" >&2
    SUDO=""
    [ "$(id -u)" -ne 0 ] && SUDO=sudo
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing >/dev/null
}

build() {
    [ -f "$BUILD/build.ninja" ] || meson setup "$BUILD" --buildtype=release >/dev/null
    ninja -C "$BUILD" >/dev/null
}

# Prints "N passed, N failed[, N skipped]" from meson's JSON test log.
summary() {
    log="$1/meson-logs/testlog.json"
    passed=$(grep -c '"result": "OK"' "$log" || true)
    failed=$(grep -c -E '"result": "(FAIL|TIMEOUT|ERROR|UNEXPECTEDPASS)"' "$log" || true)
    skipped=$(grep -c '"result": "SKIP"' "$log" || true)
    echo "$passed passed, $failed failed, $skipped skipped"
    [ "$failed" -eq 0 ]
}

case "${1:-demo}" in
demo)
    install_packages
    build
    ELSA="$BUILD/apps/elsa" exec analysis/demo.sh "$OUT"
    ;;
test)
    install_packages
    build
    status=0
    meson test -C "$BUILD" --print-errorlogs >"$BUILD/test-output.txt" 2>&1 || status=$?
    tail -n 12 "$BUILD/test-output.txt"
    summary "$BUILD" && [ "$status" -eq 0 ]
    ;;
*)
    echo "usage: ./quickstart.sh [demo|test]" >&2
    exit 1
    ;;
esac
