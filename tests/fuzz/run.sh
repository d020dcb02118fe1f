#!/bin/sh
# The fuzz harnesses of tests/fuzz (built with -Dfuzz=enabled).
#   run.sh replay BUILD SRC NAME     replay NAME's seeds and regressions once
#   run.sh groups BUILD SRC SECONDS  each harness group for SECONDS: mesh,
#                                    store, text (labels, numbers, list,
#                                    scalars: a share each), args (coeffs)
#   run.sh long BUILD SRC            every harness for $FUZZ_SECONDS (600)
#   run.sh one BUILD SRC NAME SECONDS  one harness
# BUILD is the folder of the fuzz_* programs, SRC this folder.  A fuzzing
# run grows BUILD/corpus/NAME from SRC/corpus/NAME, prints one line per
# harness ("NAME: N executions, cov C, ft F, K crashes"), copies any crash
# input to BUILD/crashes/NAME and exits 1 when there is one.  A crash input,
# once fixed, goes into SRC/regressions/NAME, which replay runs every time.
set -u
mode=$1 build=$(cd "$2" && pwd) src=$(cd "$3" && pwd)
status=0

replay() {
    name=$1
    set --
    for f in "$src/corpus/$name"/* "$src/regressions/$name"/*; do
        [ -f "$f" ] && set -- "$@" "$f"
    done
    [ $# -gt 0 ] || { echo "$name: no seeds"; return 1; }
    LSAN_OPTIONS=suppressions=$src/lsan.supp:print_suppressions=0 \
        "$build/fuzz_$name" "$@" >"$build/replay-$name.log" 2>&1 ||
        { tail -n 30 "$build/replay-$name.log"; return 1; }
    echo "$name: $# inputs replayed, no crash"
}

fuzz() {
    name=$1 seconds=$2
    timer=
    [ -x /usr/bin/time ] && timer="/usr/bin/time -f cpu:%U:%S -o $build/time-$name.txt"
    work=$build/corpus/$name
    crashes=$build/crashes/$name
    mkdir -p "$work" "$crashes"
    log=$build/fuzz-$name.log
    ( cd "$crashes" && ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 \
        LSAN_OPTIONS=suppressions=$src/lsan.supp:print_suppressions=0 \
        $timer "$build/fuzz_$name" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 \
        -max_len=65536 -print_final_stats=1 -artifact_prefix="$crashes/" \
        "$work" "$src/corpus/$name" ) >"$log" 2>&1
    rc=$?
    cpu=$(sed -n 's/^cpu:\([0-9.]*\):\([0-9.]*\)$/\1 \2/p' "$build/time-$name.txt" 2>/dev/null |
        awk '{ printf "%.0f", $1 + $2 }')
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1 | cut -d' ' -f2)
    ft=$(grep -o 'ft: [0-9]*' "$log" | tail -n 1 | cut -d' ' -f2)
    n=$(find "$crashes" -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' \
        -o -name 'oom-*' \) | wc -l)
    echo "$name: ${execs:-0} executions in ${seconds} s (${cpu:-?} CPU s), cov ${cov:-?}, ft ${ft:-?}, $n crashes"
    if [ "$rc" -ne 0 ] || [ "$n" -ne 0 ]; then
        grep -m 3 -E 'ERROR|SUMMARY|Test unit written' "$log"
        status=1
    fi
}

case "$mode" in
replay) replay "$4" || status=1 ;;
groups)
    s=$4
    fuzz mesh "$s"
    fuzz store "$s"
    for h in labels numbers list scalars; do fuzz "$h" $((s / 4)); done
    fuzz coeffs $((s / 2))
    ;;
long)
    for h in mesh store labels numbers list scalars coeffs; do fuzz "$h" "${FUZZ_SECONDS:-600}"; done
    ;;
one) fuzz "$4" "$5" ;;
*) echo "usage: run.sh replay|groups|long BUILD SRC ..."; exit 2 ;;
esac
exit $status
