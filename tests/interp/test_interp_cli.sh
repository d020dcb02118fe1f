#!/bin/sh
# The `elsa interp` command line: outputs, reports, paths, store rows, and
# every error path with its exit status (DESIGN.md section 6: 0 ok, 1 usage,
# 2 bad input, 3 numerical, 4 I/O).  Usage: test_interp_cli.sh PATH/TO/elsa
set -u
ELSA=$1
CLI_NAME=interp-cli
CLI_ONE_LINE=1
. "$(dirname "$0")/../common/cli.sh"
export OPENBLAS_NUM_THREADS=1

"$ELSA" synth arm --vertices 600 -q -o "$T/arm" || { echo "FAIL: synth arm"; exit 1; }
"$ELSA" synth bend --vertices 600 --steps 4 --angle 60 -q -o "$T/bend" || { echo "FAIL: synth bend"; exit 1; }
A=$T/arm/straight.ply; B=$T/arm/bend.ply; L=$T/arm/lbs.ply

# a pattern: N files, the report has a header and N rows, the summary
mkdir -p "$T/seq"
expect 0 "linear, 5 frames, pattern" "$ELSA" interp "$A" "$B" --frames 5 -o "$T/seq/f_%03d.obj" \
    --report "$T/frames.csv" -q
n=$(ls "$T/seq" | grep -c '^f_00[0-4]\.obj$')
[ "$n" -eq 5 ] && ok "5 frame files" || bad "expected 5 frame files, found $n"
[ -z "$(ls -A "$T/seq" | grep -v '^f_00[0-4]\.obj$')" ] && ok "no temporary file" || bad "stray files: $(ls -A "$T/seq")"
head -n 1 "$T/frames.csv" | grep -q '^frame,w1,w2,kind,closure_energy,rms_rel,max_rel,rms_rel_edge,max_rel_edge,flips,volume,' \
    && ok "report header" || bad "report header: $(head -n 1 "$T/frames.csv")"
rows=$(tail -n +2 "$T/frames.csv" | wc -l)
[ "$rows" -eq 5 ] && ok "5 report rows" || bad "expected 5 report rows, found $rows"
grep -q '^0,1,0,key,' "$T/frames.csv" && ok "frame 0 has weights 1,0" || bad "frame 0 row"
grep -q '^4,0,1,key,' "$T/frames.csv" && ok "frame 4 has weights 0,1" || bad "frame 4 row"
expect 0 "elsa info on the frames" "$ELSA" info -q "$T/seq"/f_00*.obj
grep -q "all 5 files share one connectivity" "$T/out" && ok "frames share the connectivity" \
    || bad "frames connectivity"

# -o DIR: DIR/out_0000.obj ..., the summary on stdout, --json
expect 0 "-o DIR with --json" "$ELSA" interp "$A" "$B" --frames 3 -o "$T/dir" --json -q
[ -f "$T/dir/out_0000.obj" ] && [ -f "$T/dir/out_0002.obj" ] && ok "DIR/out_0000.obj .. out_0002.obj" \
    || bad "folder output: $(ls "$T/dir" 2>&1)"
grep -q '"frames": 3' "$T/out" && grep -q '"max_rel": ' "$T/out" && grep -q '"closed": true' "$T/out" \
    && ok "json summary" || bad "json summary: $(cat "$T/out")"
expect 0 "text summary" "$ELSA" interp "$A" "$B" --frames 3 -o "$T/dir2" --format ply
[ -f "$T/dir2/out_0001.ply" ] && ok "--format ply" || bad "--format ply"
grep -q "max_rel" "$T/out" && grep -q "volume" "$T/out" && ok "summary names max_rel and volume" \
    || bad "summary: $(cat "$T/out")"

# modes
expect 0 "--keyframe-every 2" "$ELSA" interp "$A" "$B" --frames 5 -k 2 -o "$T/key" --report "$T/key.csv" -q
grep -q ',fill,' "$T/key.csv" && grep -q '^4,0,1,key,' "$T/key.csv" && ok "fill frames and a last key frame" \
    || bad "key report: $(cat "$T/key.csv")"
expect 0 "--vertex" "$ELSA" interp "$A" "$L" --frames 3 --vertex -o "$T/vert" --report "$T/vert.csv" -q
grep -q ',vertex,' "$T/vert.csv" && ok "vertex rows" || bad "vertex report"
expect 0 "--squared" "$ELSA" interp "$A" "$B" --frames 3 --squared -o "$T/sq" -q
expect 0 "--warm none" "$ELSA" interp "$A" "$B" --frames 3 --warm none -o "$T/cold" -q
expect 0 "single frame --weights to a plain file" "$ELSA" interp "$A" "$B" --weights 0.25,0.75 -o "$T/mid.obj" -q
[ -f "$T/mid.obj" ] && ok "mid.obj" || bad "no mid.obj"
B0=$T/bend/bend000.ply; B1=$T/bend/bend001.ply; B2=$T/bend/bend002.ply; B3=$T/bend/bend003.ply
expect 0 "bilinear on four" "$ELSA" interp "$B0" "$B1" "$B2" "$B3" --frames 4 -o "$T/bil" -q --report "$T/bil.csv"
rows=$(tail -n +2 "$T/bil.csv" | wc -l); [ "$rows" -eq 4 ] && ok "4 bilinear frames" || bad "bilinear rows $rows"
expect 0 "spline on three" "$ELSA" interp "$B0" "$B1" "$B2" --frames 6 --through "1,0,0;0,1,0;0.2,0.2,0.6" \
    -o "$T/spl" -q --report "$T/spl.csv"
grep -q '^2,0,1,0,key' "$T/spl.csv" && ok "the spline passes through its second point at frame 2" \
    || bad "spline rows: $(cat "$T/spl.csv")"
printf 'wA,wB\n1,0\n0.5,0.5\n# comment\n0,1\n' >"$T/w.csv"
expect 0 "--weights-csv" "$ELSA" interp "$A" "$B" --weights-csv "$T/w.csv" -o "$T/csv" -q
[ "$(ls "$T/csv" | wc -l)" -eq 3 ] && ok "3 csv frames" || bad "csv frames"

# store rows as inputs
if "$ELSA" import -q -o "$T/arm.h5" "$A" "$B" >/dev/null 2>&1; then
    expect 0 "store rows by name and #row" "$ELSA" interp "$T/arm.h5:straight" "$T/arm.h5:#1" --frames 3 -o "$T/st" -q
    expect 2 "an absent store row" "$ELSA" interp "$T/arm.h5:nosuch" "$T/arm.h5:#1" --frames 3 -o "$T/st" -q
else
    echo "skipped: store rows (elsa import failed)"
fi

# extrapolation: refused naming the frame and face, or clamped
expect 2 "extrapolation refused" "$ELSA" interp "$A" "$L" --weights -0.1,1.1 -o "$T/ex.obj" -q
err_has "frame 0: face " "the refusal names the face"
err_has "triangle inequality" "the refusal says why"
[ -f "$T/ex.obj" ] && bad "refused frame written" || ok "nothing written"
# clamped, the extrapolation embeds (its faces fold against the previous
# frame, as the skinning target does: that is no failure)
expect 0 "extrapolation clamped" "$ELSA" interp "$A" "$L" --weights -0.1,1.1 --clamp -o "$T/ex.obj"
[ -f "$T/ex.obj" ] && ok "the clamped frame written" || bad "clamped frame not written"
# far out, frames bend outside the inputs' range (crumpled): written, exit 3;
# --strict withholds them
one_line=${CLI_ONE_LINE:-0}; CLI_ONE_LINE=0 # two lines: the clamping warning, the failure
expect 3 "far extrapolation, clamped" "$ELSA" interp "$A" "$L" --range -1:6 --frames 5 --clamp -o "$T/far" -q
err_has "frames not usable (the first: frame " "the failure reported"
err_has "; written anyway" "the failure says the frames were written"
[ "$(ls "$T/far" | wc -l)" -eq 5 ] && ok "all five frames written" || bad "far frames: $(ls "$T/far")"
expect 3 "--strict withholds it" "$ELSA" interp "$A" "$L" --range -1:6 --frames 5 --clamp --strict -o "$T/far2" -q
err_has "elsa interp: frame " "the withheld frame named"
err_has "; not written (--strict)" "the withheld frame said so"
expect 0 "extrapolation clamped, again" "$ELSA" interp "$A" "$L" --weights -0.1,1.1 --clamp -o "$T/ex.obj"
err_has "warning: 1 frame with targets outside the triangle inequalities (first: frame 0: face " "the warning names the face"
grep -q "clamped" "$T/out" && ok "the summary counts clamped faces" || bad "summary: $(cat "$T/out")"
CLI_ONE_LINE=$one_line
expect 2 "range extrapolation refused before any frame is written" "$ELSA" interp "$A" "$L" --range 0:3 --frames 4 -o "$T/rng" -q
[ -d "$T/rng" ] && [ "$(ls "$T/rng" | wc -l)" -gt 0 ] && bad "frames written before the refusal" || ok "no frame written"

# errors
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n' >"$T/t1.obj"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1.2\nf 1 2 4\nf 1 3 2\nf 1 4 3\nf 2 3 4\n' >"$T/t2.obj"
expect 2 "mismatched connectivity" "$ELSA" interp "$T/t1.obj" "$T/t2.obj" --frames 3 -o "$T/mm" -q
err_has "t2.obj: connectivity differs from" "names the file"
err_has "first at face 0" "names the first differing face"
expect 2 "different vertex counts" "$ELSA" interp "$A" "$B0" --frames 3 -o "$T/mm" -q
err_has "must share one connectivity" "says the inputs must share the connectivity"
expect 1 "--frames 0" "$ELSA" interp "$A" "$B" --frames 0 -o "$T/x"
expect 1 "-o a mesh file for several frames" "$ELSA" interp "$A" "$B" --frames 3 -o "$T/g.obj"
[ -e "$T/g.obj" ] && bad "g.obj made for several frames" || ok "nothing made for -o g.obj"
expect 4 "a store row of a missing store" "$ELSA" interp "$T/none.h5:0" "$T/none.h5:1" --frames 3 -o "$T/x"
has "$T/err" "none.h5:0: cannot open: No such file" "missing store named"
mkdir -p "$T/pat" && cp "$A" "$T/pat/f_1.ply" && cp "$B" "$T/pat/f_2.ply"
expect 1 "a pattern naming an input" "$ELSA" interp "$T/pat/f_1.ply" "$T/pat/f_2.ply" --frames 3 -o "$T/pat/f_%d.ply"
cmp -s "$A" "$T/pat/f_1.ply" && ok "pattern input untouched" || bad "pattern input overwritten"
"$ELSA" import -q -o "$T/rows.h5" "$A" "$B" || bad "import for the row test"
expect 1 "--report over the store its rows come from" "$ELSA" interp "$T/rows.h5:#0" "$T/rows.h5:#1" --frames 2 -o "$T/rowsout" --report "$T/rows.h5"
expect 1 "--frames abc" "$ELSA" interp "$A" "$B" --frames abc -o "$T/x"
expect 1 "--frames 1 on a linear path" "$ELSA" interp "$A" "$B" --frames 1 -o "$T/x"
expect 1 "one input" "$ELSA" interp "$A" --frames 3 -o "$T/x"
expect 1 "five inputs, no weights" "$ELSA" interp "$A" "$B" "$A" "$B" "$A" --frames 3 -o "$T/x"
expect 1 "--path bilinear on two" "$ELSA" interp "$A" "$B" --path bilinear -o "$T/x"
expect 1 "no -o" "$ELSA" interp "$A" "$B"
expect 1 "a pattern with two conversions" "$ELSA" interp "$A" "$B" -o "$T/a_%d_%d.obj"
expect 1 "an unknown option" "$ELSA" interp "$A" "$B" --bogus -o "$T/x"
expect 1 "weights not summing to 1" "$ELSA" interp "$A" "$B" --weights 0.5,0.6 -o "$T/x.obj"
expect 1 "bad --through" "$ELSA" interp "$B0" "$B1" "$B2" --through "1,0;0,1" -o "$T/x"
expect 1 "--through not summing to 1" "$ELSA" interp "$B0" "$B1" "$B2" --through "1,1,0;0,1,0;0,0,1" -o "$T/x"
expect 1 "--keyframe-every 0" "$ELSA" interp "$A" "$B" -k 0 -o "$T/x"
expect 4 "unreadable input file" "$ELSA" interp "$T/absent.obj" "$B" --frames 3 -o "$T/x"
err_has "absent.obj" "names the unreadable file"
printf 'not a mesh\n' >"$T/garbage.off"
expect 2 "a malformed input file" "$ELSA" interp "$T/garbage.off" "$B" --frames 3 -o "$T/x"
printf '1,0\n0.5,0.5,0\n' >"$T/bad.csv"
expect 2 "bad weights CSV (field count)" "$ELSA" interp "$A" "$B" --weights-csv "$T/bad.csv" -o "$T/x"
err_has "bad.csv: line 2: 3 weights, expected 2" "names the file and line"
printf '1,0\n0.5,0.2\n' >"$T/bad2.csv"
expect 2 "bad weights CSV (sum)" "$ELSA" interp "$A" "$B" --weights-csv "$T/bad2.csv" -o "$T/x"
printf '1,0\nx,y\n' >"$T/bad3.csv"
expect 2 "bad weights CSV (not numbers)" "$ELSA" interp "$A" "$B" --weights-csv "$T/bad3.csv" -o "$T/x"
expect 4 "unreadable weights CSV" "$ELSA" interp "$A" "$B" --weights-csv "$T/absent.csv" -o "$T/x"
expect 4 "output folder in a missing folder" "$ELSA" interp "$A" "$B" --frames 3 -o "$T/no/such/dir"
expect 4 "output pattern in a missing folder" "$ELSA" interp "$A" "$B" --frames 3 -o "$T/no/such/f_%02d.obj" -q
expect 4 "report in a missing folder" "$ELSA" interp "$A" "$B" --frames 3 -o "$T/r" --report "$T/no/r.csv" -q

# help
expect 0 "--help" "$ELSA" interp --help
grep -q "keyframe-every" "$T/out" && ok "help lists the options" || bad "help text"
expect 0 "elsa --help lists interp" "$ELSA" --help
grep -q "interp" "$T/out" && ok "interp in the command list" || bad "command list"

echo "$fails failure(s)"
[ "$fails" -eq 0 ]
