#!/bin/sh
# Statistical shapes of a real pose set through the command line: the mean
# and the +-2 sd walk of mode 1 of hand-gestures bend at most 2% of their
# interior edges outside the poses' range and intersect themselves no more
# than the poses do (several gestures press fingers together: up to 204 face
# pairs); the reports, the exit status and the per-face CSV say so.
# Skipped (exit 77) when the shared data is absent.
# Usage: test_real_cli.sh PATH/TO/elsa
set -u
ELSA=$1
CLI_NAME=real-cli
. "$(dirname "$0")/../common/cli.sh"
export OPENBLAS_NUM_THREADS=1
HAND=${ELSA_DATA:-}/hand-gestures
if [ -z "${ELSA_DATA:-}" ] || [ ! -d "$HAND" ]; then
    echo "skipped: shared data 'hand-gestures' is absent (set ELSA_DATA)"
    exit 77
fi

# field NAME FILE: the first value of "NAME": in a JSON file
field() { sed -n "s/.*\"$1\": \([-0-9.e+]*\).*/\1/p" "$2" | head -n 1; }
# judged DESCRIPTION FILE: usable, outside <= 0.02, self-intersections <= the poses'
judged() {
    u=$(grep -c '"usable": true' "$2"); o=$(field outside "$2")
    si=$(field self_intersections "$2"); ex=$(field example_intersections "$2")
    [ "$u" -ge 1 ] && ok "$1: usable" || bad "$1: not usable: $(cat "$2")"
    awk -v o="$o" 'BEGIN { exit !(o >= 0 && o <= 0.02) }' && ok "$1: outside $o <= 2%" \
        || bad "$1: outside $o"
    [ "$si" -le "$ex" ] && ok "$1: $si self-intersecting pairs, the poses up to $ex" \
        || bad "$1: $si self-intersecting pairs > $ex"
}

expect 0 "import hand-gestures" "$ELSA" import -q -o "$T/hand.h5" "$HAND"
expect 0 "mean" "$ELSA" mean "$T/hand.h5" --no-store -o "$T/mean.obj" --json \
    --report-faces "$T/mean_faces.csv"
json_ok "mean"
judged "mean" "$T/out"
grep -q '"compromise": true' "$T/out" && ok "the mean is a compromise (no mesh has its lengths)" \
    || bad "mean: no compromise: $(cat "$T/out")"
exists "$T/mean.obj" "mean mesh written"
head -n 1 "$T/mean_faces.csv" | grep -q '^face,length_error,outside,intersecting$' \
    && ok "per-face CSV header" || bad "per-face CSV: $(head -n 1 "$T/mean_faces.csv")"
rows=$(($(wc -l <"$T/mean_faces.csv") - 1))
[ "$rows" -eq 3026 ] && ok "a row per face" || bad "per-face CSV has $rows rows"
expect 0 "the per-face outside drawn" "$ELSA" render "$T/mean.obj" --scalar "$T/mean_faces.csv" \
    --column outside -q -o "$T/mean_outside.png"

expect 0 "walk of mode 1 at -2 and +2 sd" "$ELSA" walk "$T/hand.h5" --mode 1 --sigmas -2:2:2 \
    --clamp -o "$T/w_%d.obj" --report "$T/walk.csv" --json -q
# -q: no JSON; the report says it
head -n 1 "$T/walk.csv" | grep -q 'usable,converged,.*outside,self_intersections,example_intersections' \
    && ok "walk report header" || bad "walk report: $(head -n 1 "$T/walk.csv")"
expect 0 "walk, JSON" "$ELSA" walk "$T/hand.h5" --mode 1 --sigmas -2:2:2 --clamp \
    -o "$T/v_%d.obj" --json
json_ok "walk"
tr '{' '\n' <"$T/out" | grep '"outside"' >"$T/meshes"
n=$(wc -l <"$T/meshes")
[ "$n" -eq 2 ] && ok "two shapes reported" || bad "walk reported $n shapes"
i=0
while read -r line; do
    echo "$line" >"$T/one"
    judged "walk shape $i" "$T/one"
    i=$((i + 1))
done <"$T/meshes"

# a crumpled result is a numerical failure: with the plain embedder, a
# combination of a fist and an open hand bends far outside
expect 3 "a crumpled in-between is not usable" "$ELSA" embed "$HAND/0.off" "$HAND/5.off" \
    -o "$T/tight.obj" --outside-max 0
err_has "outside the examples' range" "the failure names the measure"

[ "$fails" -eq 0 ] && echo "all ok" || echo "$fails failure(s)"
[ "$fails" -eq 0 ]
