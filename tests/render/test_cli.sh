#!/bin/sh
# `elsa render` and `elsa plot` on the command line: pictures written, help,
# and every error path with its exit status and one-line message.
# Usage: test_cli.sh PATH/TO/elsa
set -u
ELSA=$1
CLI_NAME=render-cli
CLI_ONE_LINE=1
. "$(dirname "$0")/../common/cli.sh"
# png_size FILE: "W H" from the IHDR chunk
png_size() {
    od -An -tu1 -j16 -N8 "$1" | awk '{printf "%d %d\n", $1*16777216+$2*65536+$3*256+$4, $5*16777216+$6*65536+$7*256+$8}'
}
is_png() { [ "$(od -An -c -j1 -N3 "$1" | tr -d ' ')" = "PNG" ]; }

"$ELSA" synth icosahedron -q -o "$T/ico" || { echo "FAIL: elsa synth"; exit 1; }
A=$T/ico/regular.ply; B=$T/ico/pushed.ply
mkdir "$T/pics"

expect 0 "render --help" "$ELSA" render --help
grep -q -- '--grid CxR' "$T/out" && ok "help lists --grid" || bad "help text"

if "$ELSA" render "$A" -o "$T/pics/probe.png" >/dev/null 2>"$T/err"; then
    rendering=1
else
    rendering=0
    if grep -q 'built without rendering' "$T/err"; then
        ok "built without rendering: exit 4 and says so"
    else bad "render fails: $(cat "$T/err")"; fi
fi

if [ "$rendering" -eq 1 ]; then
    expect 0 "render one mesh" "$ELSA" render "$A" -o "$T/pics/one.png" --size 320x240 --view iso
    is_png "$T/pics/one.png" && ok "one.png is a PNG" || bad "one.png is not a PNG"
    [ "$(png_size "$T/pics/one.png")" = "320 240" ] && ok "one.png 320x240" || bad "one.png size $(png_size "$T/pics/one.png")"
    [ "$(stat -c %s "$T/pics/one.png")" -gt 3000 ] && ok "one.png not trivial" || bad "one.png too small"
    grep -q 'wrote .*one.png (320x240, 1 mesh)' "$T/out" && ok "reports what it wrote" || bad "output: $(cat "$T/out")"
    expect 0 "contact sheet 2x1 with captions" "$ELSA" render "$A" "$B" --grid 2x1 --panel-size 200x200 \
        --captions "regular,pushed" --wireframe --flat --color 0.8,0.5,0.3 -q -o "$T/pics/sheet.png"
    set -- $(png_size "$T/pics/sheet.png")
    [ "$1" -eq 400 ] && [ "$2" -gt 200 ] && ok "sheet 400 wide, caption strip below" || bad "sheet size $1x$2"
    [ ! -s "$T/out" ] && ok "-q prints nothing" || bad "-q printed: $(cat "$T/out")"
    # scalars: one per face (20) and one per vertex (12, with a header)
    i=0; : >"$T/face.txt"; while [ $i -lt 20 ]; do echo "$i.5" >>"$T/face.txt"; i=$((i + 1)); done
    printf 'error\n' >"$T/vert.csv"; i=0; while [ $i -lt 12 ]; do echo "0.0$i" >>"$T/vert.csv"; i=$((i + 1)); done
    expect 0 "per-face scalar with colour bar" "$ELSA" render "$A" --scalar "$T/face.txt" --colorbar \
        --label "rel. error" --range 0:25 -q -o "$T/pics/face.png"
    expect 0 "per-vertex scalar, coolwarm" "$ELSA" render "$A" "$B" --grid 2x1 --scalar "$T/vert.csv" \
        --colormap coolwarm --colorbar -q -o "$T/pics/vert.png"
    expect 0 "overlay of two meshes, colours #rrggbb" "$ELSA" render "$A" "$B" --color '#ff0000' \
        --color 0,0,1 --view 1,2,3 --fov 0 -q -o "$T/pics/overlay.png"
fi

# usage errors (exit 1)
expect 1 "bad --size" "$ELSA" render "$A" --size 100 -o "$T/pics/x.png"
expect 1 "zero --size" "$ELSA" render "$A" --size 0x50 -o "$T/pics/x.png"
expect 1 "bad --view" "$ELSA" render "$A" --view sideways -o "$T/pics/x.png"
expect 1 "bad --up" "$ELSA" render "$A" --up w -o "$T/pics/x.png"
err_has "--up 'w': not x, y, z, -x, -y or -z" "bad --up named"
expect 1 "bad --grid" "$ELSA" render "$A" --grid 3 -o "$T/pics/x.png"
expect 1 "bad --color" "$ELSA" render "$A" --color 2,0,0 -o "$T/pics/x.png"
expect 1 "bad --range" "$ELSA" render "$A" --range 3:1 -o "$T/pics/x.png"
expect 1 "bad --ssaa" "$ELSA" render "$A" --ssaa 9 -o "$T/pics/x.png"
expect 1 "no output" "$ELSA" render "$A"
expect 1 "output not .png" "$ELSA" render "$A" -o "$T/pics/x.jpg"
expect 1 "no meshes" "$ELSA" render -o "$T/pics/x.png"
expect 1 "unknown option" "$ELSA" render "$A" --frobnicate -o "$T/pics/x.png"
if [ "$rendering" -eq 1 ]; then
    expect 1 "grid too small for the meshes" "$ELSA" render "$A" "$B" "$A" --grid 2x1 -o "$T/pics/x.png"
    grep -q '2 panels for 3 meshes' "$T/err" && ok "says 2 panels for 3 meshes" || bad "grid message"
    expect 1 "too many captions" "$ELSA" render "$A" "$B" --grid 2x1 --captions a,b,c -o "$T/pics/x.png"
    expect 1 "image too small for the grid" "$ELSA" render "$A" "$B" --grid 2x1 --size 30x30 -o "$T/pics/x.png"
    expect 1 "two colours for three meshes" "$ELSA" render "$A" "$B" "$A" --color 1,0,0 --color 0,1,0 -o "$T/pics/x.png"
    expect 1 "colour bar without scalars" "$ELSA" render "$A" --colorbar -o "$T/pics/x.png"
    # bad input (exit 2)
    printf '1\n2\n3\n' >"$T/three.txt"
    expect 2 "scalar count mismatch" "$ELSA" render "$A" --scalar "$T/three.txt" -o "$T/pics/x.png"
    grep -q '3 values, but .* has 12 vertices and 20 faces' "$T/err" && ok "names both counts" || bad "mismatch message"
    expect 2 "--per face with vertex count" "$ELSA" render "$A" --scalar "$T/vert.csv" --per face -o "$T/pics/x.png"
    printf '1\n2\nabc\n' >"$T/badval.txt"
    expect 2 "scalar not a number" "$ELSA" render "$A" --scalar "$T/badval.txt" -o "$T/pics/x.png"
    # nan is a missing value (gray); inf, and a number beyond a double, are refused
    sed '3s/.*/nan/' "$T/vert.csv" >"$T/nan.csv"
    expect 0 "scalar nan: a missing value" "$ELSA" render "$A" --scalar "$T/nan.csv" -q -o "$T/pics/nan.png"
    sed '5s/.*/-inf/' "$T/nan.csv" >"$T/inf.csv"
    expect 2 "scalar -inf refused" "$ELSA" render "$A" --scalar "$T/inf.csv" -o "$T/pics/x.png"
    err_has "inf.csv: line 5 (value 4): '-inf' is not finite" "names the file, line and value"
    sed '13s/.*/1e999/' "$T/vert.csv" >"$T/big.csv"
    expect 2 "scalar overflowing a double refused" "$ELSA" render "$A" --scalar "$T/big.csv" -o "$T/pics/x.png"
    err_has "big.csv: line 13 (value 12): '1e999' is not finite" "names the overflowing value"
    printf 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n' >"$T/bad.off"
    expect 2 "invalid mesh" "$ELSA" render "$T/bad.off" -o "$T/pics/x.png"
    # I/O failures (exit 4)
    expect 4 "missing mesh file" "$ELSA" render "$T/nosuch.ply" -o "$T/pics/x.png"
    # --column: a column of a CSV with a header (as --report-faces writes)
    { echo "face,length_error,outside,intersecting"; i=0
      while [ $i -lt 20 ]; do echo "$i,0.0$i,$((i % 2)),0"; i=$((i + 1)); done; } >"$T/faces.csv"
    expect 0 "--column outside" "$ELSA" render "$A" --scalar "$T/faces.csv" --column outside \
        --colorbar -q -o "$T/pics/col.png"
    expect 2 "--column absent from the header" "$ELSA" render "$A" --scalar "$T/faces.csv" \
        --column bending -o "$T/pics/x.png"
    err_has "no column 'bending' in the header" "the missing column named"
    { echo "face,outside"; echo "0"; } >"$T/short.csv"
    expect 2 "--column: a line without the field" "$ELSA" render "$A" --scalar "$T/short.csv" \
        --column outside -o "$T/pics/x.png"
    err_has "line 2: no field 2 ('outside')" "the short line named"
    expect 1 "--column without --scalar" "$ELSA" render "$A" --column outside -o "$T/pics/x.png"
    expect 4 "missing scalar file" "$ELSA" render "$A" --scalar "$T/nosuch.txt" -o "$T/pics/x.png"
    expect 4 "output folder missing" "$ELSA" render "$A" -o "$T/nodir/x.png"
    [ ! -e "$T/pics/x.png" ] && ok "no output after errors" || bad "x.png written by a failing run"
    leftovers=$(ls -A "$T/pics" | grep -c '^\.')
    [ "$leftovers" -eq 0 ] && ok "no temporary files left" || bad "temporary files left: $(ls -A "$T/pics")"
fi

# ---- plot ----
cat >"$T/scores.csv" <<CSV
name,expression,pc1,pc2,variance
s0_neutral,neutral,-1.2,0.3,0.52
s0_happy,happy,2.1,0.8,0.21
s0_angry,angry,0.4,-1.9,0.12
s1_neutral,neutral,-1.0,0.1,0.08
s1_happy,happy,2.4,1.1,0.04
s1_angry,angry,0.2,-2.2,0.03
CSV
expect 0 "plot --help" "$ELSA" plot --help
expect 1 "plot: unknown kind" "$ELSA" plot pie "$T/scores.csv" -o "$T/pics/p.png"
expect 1 "plot: no kind" "$ELSA" plot
expect 1 "plot: no output" "$ELSA" plot scatter "$T/scores.csv" --x pc1 --y pc2
expect 1 "plot: bad --size" "$ELSA" plot scatter "$T/scores.csv" --x pc1 --y pc2 --size 5 -o "$T/pics/p.png"
expect 1 "plot: unknown column" "$ELSA" plot scatter "$T/scores.csv" --x pc1 --y pc9 -o "$T/pics/p.png"
grep -q "y column 'pc9' is not in the file (columns: name, expression, pc1, pc2, variance)" "$T/err" \
    && ok "lists the columns" || bad "column message"
# an output that is the input CSV, or both outputs one file: refused before writing
printf 'a,b\n1,2\n3,4\n' >"$T/ok.csv"; cp "$T/ok.csv" "$T/ok.orig"
expect 1 "plot: --script is the CSV" "$ELSA" plot scatter "$T/ok.csv" --x a --y b -o "$T/pics/o.png" --script "$T/ok.csv"
err_has "would overwrite the input" "says the CSV would be overwritten"
cmp -s "$T/ok.csv" "$T/ok.orig" && ok "CSV untouched" || bad "CSV overwritten"
[ ! -e "$T/pics/o.png" ] && ok "no figure written" || bad "o.png written"
(cd "$T" && expect 1 "plot: --script ./ spelling of the CSV" "$ELSA" plot lines ok.csv --x a --y b -o pics/o.png --script ./ok.csv)
ln -s ok.csv "$T/link.png"
expect 1 "plot: -o a symlink to the CSV" "$ELSA" plot scatter "$T/ok.csv" --x a --y b -o "$T/link.png"
err_has "link.png: would overwrite the input" "names the figure"
cmp -s "$T/ok.csv" "$T/ok.orig" && [ -L "$T/link.png" ] && ok "CSV and link untouched" || bad "CSV or link changed"
cp "$T/ok.csv" "$T/fig.gp"
expect 1 "plot: the default script FIG.gp is the CSV" "$ELSA" plot bars "$T/fig.gp" --y b -o "$T/fig.png"
cmp -s "$T/fig.gp" "$T/ok.orig" && ok "fig.gp untouched" || bad "fig.gp overwritten"
expect 1 "plot: -o and --script one file" "$ELSA" plot scatter "$T/ok.csv" --x a --y b -o "$T/pics/o.png" --script "$T/pics/./o.png"
err_has "given for two outputs" "says so"
[ ! -e "$T/pics/o.png" ] && ok "nothing written" || bad "o.png written"
# ragged rows and values that are not numbers: every kind, exit 2 with file, line, column
printf 'a,b\n1,2\n3\n' >"$T/ragged.csv"
printf 'a,b\n1,2\n# a comment\n\n3,abc\n' >"$T/word.csv"
printf 'a,b\n1,2\n3,4,5\n' >"$T/extra.csv"
printf 'a,b\n1,inf\n3,4\n' >"$T/inf.csv"
printf 'a,b\n1,\n3,4\n' >"$T/empty.csv"
for kind in scatter lines bars; do
    expect 2 "plot $kind: ragged row" "$ELSA" plot $kind "$T/ragged.csv" --x a --y b -o "$T/pics/r.png"
    err_has "ragged.csv: line 3, column 2 (b): missing (1 field, but line 1, the header, has 2)" "$kind: names file, line, column"
    expect 2 "plot $kind: not a number" "$ELSA" plot $kind "$T/word.csv" --x a --y b -o "$T/pics/r.png"
    err_has "word.csv: line 5, column 2 (b): 'abc' is not a number" "$kind: names file, line, column"
    expect 2 "plot $kind: extra field" "$ELSA" plot $kind "$T/extra.csv" --x a --y b -o "$T/pics/r.png"
    err_has "extra.csv: line 3, column 3: extra" "$kind: names the extra column"
    expect 2 "plot $kind: inf" "$ELSA" plot $kind "$T/inf.csv" --x a --y b -o "$T/pics/r.png"
    err_has "inf.csv: line 2, column 2 (b): 'inf' is not finite" "$kind: inf named"
    expect 2 "plot $kind: empty value" "$ELSA" plot $kind "$T/empty.csv" --x a --y b -o "$T/pics/r.png"
    err_has "empty.csv: line 2, column 2 (b): empty" "$kind: empty value named"
done
printf 'a,b\nx,2\n' >"$T/xword.csv"
expect 2 "plot scatter: x not a number" "$ELSA" plot scatter "$T/xword.csv" --x a --y b -o "$T/pics/r.png"
err_has "line 2, column 1 (a): 'x' is not a number" "names the x column"
printf ',a,b\na,0,1\nb,1\n' >"$T/hragged.csv"
expect 2 "plot heatmap: ragged row" "$ELSA" plot heatmap "$T/hragged.csv" -o "$T/pics/r.png"
err_has "hragged.csv: line 3, column 3: missing" "heatmap: names line and column"
printf '0,1\n1,inf\n' >"$T/hinf.csv"
expect 2 "plot heatmap: inf" "$ELSA" plot heatmap "$T/hinf.csv" -o "$T/pics/r.png"
err_has "hinf.csv: line 2, column 2: 'inf' is not finite" "heatmap: inf named"
printf 'a,b' >"$T/hhead.csv"
expect 2 "plot heatmap: a header and no newline" "$ELSA" plot heatmap "$T/hhead.csv" -o "$T/pics/r.png"
[ ! -e "$T/pics/r.png" ] && ok "no figure after bad input" || bad "r.png written"
expect 1 "plot --by without --labels" "$ELSA" plot heatmap "$T/hinf.csv" --by group -o "$T/pics/r.png"
expect 1 "plot bars --by" "$ELSA" plot bars "$T/scores.csv" --y variance --by g --labels "$T/scores.csv" -o "$T/pics/r.png"
expect 4 "plot --labels missing" "$ELSA" plot heatmap "$T/hinf.csv" --by g --labels "$T/nosuch.csv" -o "$T/pics/r.png"
grep -q "^wrote" "$T/out" && bad "plot --labels missing still says it wrote the figure" || ok "plot --labels missing: no wrote line"
expect 4 "plot: missing CSV" "$ELSA" plot lines "$T/nosuch.csv" --x pc1 --y pc2 -o "$T/pics/p.png"
ELSA_GNUPLOT=/nonexistent/gnuplot expect 4 "plot: gnuplot missing" "$ELSA" plot scatter "$T/scores.csv" --x pc1 --y pc2 -o "$T/pics/p.png"
grep -q 'gnuplot not found' "$T/err" && ok "says gnuplot not found" || bad "gnuplot message"
if command -v gnuplot >/dev/null 2>&1; then
    expect 0 "plot scatter coloured by label" "$ELSA" plot scatter "$T/scores.csv" --x pc1 --y pc2 \
        --color-by expression --title "PCA scores" -q -o "$T/pics/scatter.png"
    is_png "$T/pics/scatter.png" && ok "scatter.png is a PNG" || bad "scatter.png"
    [ "$(png_size "$T/pics/scatter.png")" = "800 600" ] && ok "scatter 800x600" || bad "scatter size"
    [ -f "$T/pics/scatter.gp" ] && ok "script beside it" || bad "no scatter.gp"
    rm "$T/pics/scatter.png"
    (cd "$T/pics" && gnuplot scatter.gp) && [ -s "$T/pics/scatter.png" ] && ok "script re-runs on its own" || bad "script does not re-run"
    expect 0 "plot lines" "$ELSA" plot lines "$T/scores.csv" --x pc1 --y pc2,variance --size 640x400 -q -o "$T/pics/lines.png"
    [ "$(png_size "$T/pics/lines.png")" = "640 400" ] && ok "lines 640x400" || bad "lines size"
    expect 0 "plot bars" "$ELSA" plot bars "$T/scores.csv" --x name --y variance -q -o "$T/pics/bars.png"
    printf ',a,b\na,0,1.5\nb,1.5,0\n' >"$T/dist.csv"
    expect 0 "plot heatmap" "$ELSA" plot heatmap "$T/dist.csv" --title distances -q -o "$T/pics/heat.png"
    expect 2 "plot heatmap of a non-matrix" "$ELSA" plot heatmap "$T/scores.csv" -o "$T/pics/h2.png"
    # 60 rows: every third name (labels 16 pixels apart); grouped by a label: blocks
    awk 'BEGIN { printf "name"; for (j = 0; j < 60; j++) printf ",row_%02d", j; print "";
        for (i = 0; i < 60; i++) { printf "row_%02d", i; for (j = 0; j < 60; j++) printf ",%d", (i - j) * (i - j); print "" } }' >"$T/d60.csv"
    awk 'BEGIN { print "name,group,other"; for (i = 0; i < 60; i++) printf "row_%02d,g%d,x\n", i, i % 4 }' >"$T/l60.csv"
    expect 0 "plot heatmap of 60 rows" "$ELSA" plot heatmap "$T/d60.csv" -q -o "$T/pics/h60.png"
    has "$T/pics/h60.gp" "one row in 3 named" "60 rows at 800x600: every third name"
    has "$T/pics/h60.gp" "'row_03' 3, " "row_03 named"
    grep -q "'row_01'" "$T/pics/h60.gp" && bad "row_01 named: labels overlap" || ok "row_01 not named"
    expect 0 "plot heatmap of 60 rows, 1600x1600" "$ELSA" plot heatmap "$T/d60.csv" --size 1600x1600 -q -o "$T/pics/h60b.png"
    grep -q "named (labels" "$T/pics/h60b.gp" && bad "large picture thinned" || ok "every name at 1600x1600"
    expect 0 "plot heatmap --by a label" "$ELSA" plot heatmap "$T/d60.csv" --by group --labels "$T/l60.csv" -q -o "$T/pics/h60g.png"
    [ "$(grep -c "^set arrow" "$T/pics/h60g.gp")" -eq 6 ] && ok "3 separators each way" || bad "separators: $(grep -c "^set arrow" "$T/pics/h60g.gp")"
    has "$T/pics/h60g.gp" "^set ytics ('g0' 7.0, " "a tic per block, at its middle"
    has "$T/pics/h60g.gp" "^set xlabel 'group'" "the label names the axis"
    is_png "$T/pics/h60g.png" && ok "grouped heat map drawn" || bad "h60g.png"
    grep -v '^row_07,' "$T/l60.csv" >"$T/l59.csv"
    expect 2 "--by with a row missing from the labels" "$ELSA" plot heatmap "$T/d60.csv" --by group --labels "$T/l59.csv" -o "$T/pics/x.png"
    err_has "d60.csv: row 'row_07' (line 9) has no group label" "the missing row named"
    expect 2 "--by a column the labels lack" "$ELSA" plot heatmap "$T/d60.csv" --by colour --labels "$T/l60.csv" -o "$T/pics/x.png"
    err_has "l60.csv: no column 'colour'" "the missing column named"
    printf 'name,a,b\nr,1,2\n' >"$T/wide.csv"
    printf 'name,group\nr,x\n' >"$T/lw.csv"
    expect 1 "--by on a matrix that is not square" "$ELSA" plot heatmap "$T/wide.csv" --by group --labels "$T/lw.csv" -o "$T/pics/x.png"
    err_has "grouping needs a square matrix (this one is 1 x 2)" "says why"
    [ -e "$T/pics/x.png" ] && bad "a figure after a refused --by" || ok "no figure"
    expect 4 "plot: output folder missing" "$ELSA" plot bars "$T/scores.csv" --y variance -o "$T/nodir/b.png"
    err_has "nodir/b.png: cannot write: folder" "names the figure"
    expect 4 "plot: script folder missing" "$ELSA" plot bars "$T/scores.csv" --y variance -o "$T/pics/b2.png" --script "$T/nodir/b.gp"
    err_has "nodir/b.gp: cannot write: folder" "names the script"
    [ ! -e "$T/pics/b2.png" ] && ok "no figure without its script" || bad "b2.png written"
    printf 'a,b\n1,2\n2,NaN\n3,nan\n4,5\n' >"$T/missing.csv"
    expect 0 "plot lines: NaN is a missing value" "$ELSA" plot lines "$T/missing.csv" --x a --y b -q -o "$T/pics/missing.png"
    leftovers=$(ls -A "$T/pics" | grep -c '^\.')
    [ "$leftovers" -eq 0 ] && ok "no temporary plot files left" || bad "temporary files: $(ls -A "$T/pics")"
else
    echo "skip: gnuplot not installed, plots not drawn"
fi

if [ "${ELSA_KEEP_PICS:-}" ]; then mkdir -p "$ELSA_KEEP_PICS" && cp "$T"/pics/*.png "$ELSA_KEEP_PICS"/ 2>/dev/null; fi
[ "$fails" -eq 0 ] && echo "all passed" || echo "$fails failed"
[ "$fails" -eq 0 ]
