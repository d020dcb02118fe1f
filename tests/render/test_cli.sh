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
    printf 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n' >"$T/bad.off"
    expect 2 "invalid mesh" "$ELSA" render "$T/bad.off" -o "$T/pics/x.png"
    # I/O failures (exit 4)
    expect 4 "missing mesh file" "$ELSA" render "$T/nosuch.ply" -o "$T/pics/x.png"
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
    expect 4 "plot: output folder missing" "$ELSA" plot bars "$T/scores.csv" --y variance -o "$T/nodir/b.png"
    leftovers=$(ls -A "$T/pics" | grep -c '^\.')
    [ "$leftovers" -eq 0 ] && ok "no temporary plot files left" || bad "temporary files: $(ls -A "$T/pics")"
else
    echo "skip: gnuplot not installed, plots not drawn"
fi

if [ "${ELSA_KEEP_PICS:-}" ]; then mkdir -p "$ELSA_KEEP_PICS" && cp "$T"/pics/*.png "$ELSA_KEEP_PICS"/ 2>/dev/null; fi
[ "$fails" -eq 0 ] && echo "all passed" || echo "$fails failed"
[ "$fails" -eq 0 ]
