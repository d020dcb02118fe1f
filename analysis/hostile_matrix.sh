#!/bin/sh
# Every crafted store of tests/hostile against every store command: each
# run must exit 2 (the damage named in one line) or, where the command does
# not read the damaged part, succeed; never crash or hang (60 s), never
# change a file it read.  Prints one line per store and the figures
# "N bad inputs tried, N refused cleanly, N crashes, N inputs overwritten".
# (procrustes runs with --no-store: its GPA is otherwise written into the
# store, an update by copy-on-write, not damage.)
# Usage: analysis/hostile_matrix.sh BUILD   (BUILD: a build folder)
set -u
B=${1:-build}
ELSA=$B/apps/elsa MAKE=${HOSTILE_STORE:-$B/tests/hostile/hostile_store}
T=$(mktemp -d "${TMPDIR:-/tmp}/elsa-matrix-XXXXXX")
trap 'rm -rf "$T"' EXIT
"$ELSA" synth faces --vertices 200 --subjects 3 --format ply -q -o "$T/f"
"$ELSA" import -q -o "$T/s.h5" --labels "$T/f/labels.csv" "$T/f"
"$ELSA" pca -q "$T/s.h5"
"$ELSA" mean -q "$T/s.h5"
name=$("$ELSA" info "$T/s.h5" | sed -n 's/  rows: \([^ ,]*\).*/\1/p')
hex=$(printf '%s' "$name" | od -An -tx1 | tr -d ' \n')
mkdir -p "$T/h" "$T/o"
n=0
while read -r out kind; do
    "$MAKE" "$T/s.h5" "$T/h/$out" $kind || echo "cannot make $out"
done <<EOM
rows12.h5 rows 1000000000000
rows7.h5 rows 10000000
rows1.h5 rows 10
len300.h5 length 4 7 1e300
lenneg.h5 length 1 2 -0.01
lenzero.h5 length 2 0 0
lennan.h5 length 3 5 nan
leninf.h5 length 0 9 inf
dup.h5 name 1 $hex
utf.h5 name 0 fffe
nl.h5 name 0 610a62
empty.h5 name 2 00
lab.h5 label subject 0 c328
posnan.h5 position 0 4 nan
posbig.h5 position 5 7 1e39
bendinf.h5 bending 0 5 inf
bendbig.h5 bending 2 5 4
res.h5 results-dataset
cnames.h5 corrupt /shapes/names
clen.h5 corrupt /shapes/lengths
cpos.h5 corrupt /shapes/positions
cbend.h5 corrupt /shapes/bending
csrc.h5 corrupt /provenance/inputs
EOM
tried=0 refused=0 ok=0 crashes=0 hangs=0 overwritten=0
for h in "$T"/h/*.h5; do
    line="$(basename "$h"):"
    for c in "info --verify" "export --row 0 -o $T/o/x.obj" "export --lengths --row 2" \
             "mean --no-store" "pca --no-store" "dist -o $T/o/d.csv" "walk --mode 1 --sigmas -1:1:2 -o $T/o/w_%d.obj" \
             "project" "procrustes --no-store" "expr --no-store --from neutral --to happy" "compare" \
             "interp $h:#0 $h:#1 --frames 2 -o $T/o/i_%d.obj -q"; do
        sum=$(md5sum "$h")
        case $c in interp*) set -- $c ;; *) set -- $c "$h" ;; esac
        timeout 60 "$ELSA" "$@" >"$T/out" 2>"$T/err"
        st=$?
        tried=$((tried + 1))
        [ "$(md5sum "$h")" = "$sum" ] || overwritten=$((overwritten + 1))
        if [ "$st" -eq 124 ]; then
            crashes=$((crashes + 1)) hangs=$((hangs + 1)); line="$line ${1}:HANG"
        elif [ "$st" -gt 124 ] || grep -q -E "Sanitizer|runtime error" "$T/err"; then
            crashes=$((crashes + 1)); line="$line ${1}:CRASH($st)"
        elif [ "$st" -eq 0 ]; then
            ok=$((ok + 1)); line="$line ${1}:0"
        elif [ "$(wc -l <"$T/err")" -le 2 ] && head -n 1 "$T/err" | grep -q '^elsa [a-z-]*: '; then
            refused=$((refused + 1)); line="$line ${1}:$st"
        else
            line="$line ${1}:$st(messy)"
        fi
    done
    echo "$line"
done
echo "matrix: $tried bad inputs tried, $refused refused cleanly, $ok succeeded (not reading the damage), $crashes crashes ($hangs of them hangs past 60 s), $overwritten inputs overwritten"
