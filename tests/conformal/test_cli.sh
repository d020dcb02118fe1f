#!/bin/sh
# `elsa conformal` and `elsa close-holes` on the command line: outputs,
# the JSON summary, and the error paths with their exit status.
# Usage: test_cli.sh PATH/TO/elsa
set -u
ELSA=$1
CLI_NAME=conformal-cli
CLI_ONE_LINE=1
. "$(dirname "$0")/../common/cli.sh"
# inputs: an icosahedron (closed), an open face disk, a torus
expect 0 "synth icosahedron" "$ELSA" synth icosahedron --format obj -q -o "$T/ico"
expect 0 "synth faces" "$ELSA" synth faces --subjects 1 --expressions neutral --vertices 400 --format obj -q -o "$T/face"
expect 0 "synth torus" "$ELSA" synth torus-barrel --vertices 300 --format obj -q -o "$T/torus"
FACE=$(ls "$T/face"/*.obj | head -n 1)
TORUS=$(ls "$T/torus"/*.obj | head -n 1)

expect 0 "conformal with all outputs" "$ELSA" conformal "$T/ico/pushed.obj" --steps 3 \
    -o "$T/m_%02d.obj" --factors "$T/u.txt" --sphere "$T/s.obj"
for f in m_00.obj m_01.obj m_02.obj u.txt s.obj; do
    [ -f "$T/$f" ] && ok "wrote $f" || bad "no $f"; done
[ "$(wc -l < "$T/u.txt")" -eq 12 ] && ok "12 factors" || bad "factor count"
grep -q "^frame 2 k=1.0000: closure" "$T/out" && ok "quality line" || bad "no quality line"
expect 0 "conformal --json" "$ELSA" conformal "$T/ico/pushed.obj" --json -o "$T/j_%d.obj" --steps 2
grep -q '"frames": \[' "$T/out" && grep -q '"max_rel"' "$T/out" && ok "json frames" || bad "json: $(cat "$T/out")"
expect 0 "close-holes" "$ELSA" close-holes "$FACE" -o "$T/closed.obj" --rings 2 --bulge 0.5
grep -q "closed 1 boundary loop" "$T/out" && ok "close-holes report" || bad "report: $(cat "$T/out")"
FC=$T/face_copy.obj
cp "$FACE" "$FC"
expect 1 "close-holes -o its input" "$ELSA" close-holes "$FC" -o "$FC"
cmp -s "$FACE" "$FC" && ok "close-holes input untouched" || bad "close-holes input overwritten"
expect 1 "conformal --factors its input" "$ELSA" conformal "$FC" --factors "$FC"
expect 0 "close-holes --json" "$ELSA" close-holes "$FACE" -o "$T/closed2.obj" --json
grep -q '"loops": 1' "$T/out" && ok "close-holes json" || bad "json: $(cat "$T/out")"
expect 0 "closed face to sphere" "$ELSA" conformal "$T/closed.obj" --sphere "$T/fs.obj" -q
expect 0 "elsa info sphere" "$ELSA" info "$T/fs.obj"
grep -q "genus 0" "$T/out" && ok "sphere genus 0" || bad "info: $(cat "$T/out")"

# errors
expect 2 "open mesh" "$ELSA" conformal "$FACE"
grep -q "close-holes" "$T/err" && ok "suggests close-holes" || bad "message: $(cat "$T/err")"
expect 2 "torus" "$ELSA" conformal "$TORUS"
grep -q "genus 1" "$T/err" && ok "names genus 1" || bad "message: $(cat "$T/err")"
expect 4 "missing file" "$ELSA" conformal "$T/none.obj"
expect 1 "no mesh" "$ELSA" conformal
expect 1 "two meshes" "$ELSA" conformal "$T/ico/pushed.obj" "$T/ico/regular.obj"
expect 1 "--steps 1" "$ELSA" conformal "$T/ico/pushed.obj" --steps 1
expect 1 "--steps x" "$ELSA" conformal "$T/ico/pushed.obj" --steps x
expect 1 "pattern without %d" "$ELSA" conformal "$T/ico/pushed.obj" -o "$T/m.obj"
expect 1 "pattern with two %d" "$ELSA" conformal "$T/ico/pushed.obj" -o "$T/m%d_%d.obj"
expect 1 "pattern with %s" "$ELSA" conformal "$T/ico/pushed.obj" -o "$T/m%s.obj"
expect 1 "bad frame extension" "$ELSA" conformal "$T/ico/pushed.obj" -o "$T/m%d.txt"
expect 1 "--clamp with --refuse" "$ELSA" conformal "$T/ico/pushed.obj" --clamp --refuse
expect 1 "--pole out of range" "$ELSA" conformal "$T/ico/pushed.obj" --pole 12
expect 1 "--tol 0" "$ELSA" conformal "$T/ico/pushed.obj" --tol 0
expect 1 "unknown option" "$ELSA" conformal "$T/ico/pushed.obj" --bogus
expect 4 "unwritable factors" "$ELSA" conformal "$T/ico/pushed.obj" --factors "$T/no/dir/u.txt"
expect 1 "close-holes without -o" "$ELSA" close-holes "$FACE"
expect 1 "close-holes --rings -1" "$ELSA" close-holes "$FACE" -o "$T/c.obj" --rings -1
expect 1 "close-holes --bulge x" "$ELSA" close-holes "$FACE" -o "$T/c.obj" --bulge x
# --bulge is bounded (|H| <= 10: a rim slope of 87 degrees); unbounded, 1e50
# would write, with exit 0, coordinates near 1e307 that elsa refuses to read
expect 1 "close-holes --bulge 1e50" "$ELSA" close-holes "$FACE" -o "$T/c.obj" --bulge 1e50
err_has "need a number in -10..10" "--bulge range named"
expect 1 "close-holes --bulge -10.5" "$ELSA" close-holes "$FACE" -o "$T/c.obj" --bulge -10.5
expect 1 "close-holes --bulge inf" "$ELSA" close-holes "$FACE" -o "$T/c.obj" --bulge inf
[ ! -e "$T/c.obj" ] && ok "no output on a bad --bulge" || bad "wrote $T/c.obj"
expect 0 "close-holes --rings 3 --bulge 10" "$ELSA" close-holes "$FACE" -o "$T/c10.obj" --rings 3 --bulge 10 -q
expect 0 "the bulge 10 fill reads back" "$ELSA" info "$T/c10.obj"
expect 0 "close-holes --rings 3 --bulge -10" "$ELSA" close-holes "$FACE" -o "$T/c10.obj" --rings 3 --bulge -10 -q
expect 0 "the bulge -10 fill reads back" "$ELSA" info "$T/c10.obj"
# the new geometry is checked: a hole whose centroid is one of its vertices
# (a zero-length edge to the fan's centre), or lies on the line of one of
# its sides (a zero-area fan face), is refused and nothing is written
printf 'v 0 0 0\nv 2 0 0\nv -1 1 0\nv -1 -1 0\nf 1 2 3\nf 1 3 4\n' >"$T/dart.obj"
expect 2 "close-holes: centroid on a vertex" "$ELSA" close-holes "$T/dart.obj" -o "$T/d.obj"
err_has "dart.obj: close holes: hole 0 (at vertex 0): new face 2 has a zero-length edge between vertices 0 and 4" "zero-length edge named"
[ ! -e "$T/d.obj" ] && ok "no output on a zero-length edge" || bad "wrote $T/d.obj"
printf 'v 0 0 0\nv 2 0 0\nv -1 1 0\nv -3 -1 0\nf 1 2 3\nf 1 3 4\n' >"$T/flat.obj"
expect 2 "close-holes: centroid on a side's line" "$ELSA" close-holes "$T/flat.obj" -o "$T/d.obj"
err_has "new face 2 (vertices 1, 0, 4) is degenerate (zero area)" "degenerate face named"
[ ! -e "$T/d.obj" ] && ok "no output on a degenerate face" || bad "wrote $T/d.obj"
expect 0 "close-holes: the same domed" "$ELSA" close-holes "$T/flat.obj" -o "$T/d.obj" --bulge 0.5 -q
expect 0 "the domed fill reads back" "$ELSA" info "$T/d.obj"
# a fill beyond the float range the reader accepts is not written
printf 'v 3e38 0 0\nv 0 3e38 0\nv -3e38 0 0\nf 1 2 3\n' >"$T/huge.obj"
expect 2 "close-holes: fill beyond float range" "$ELSA" close-holes "$T/huge.obj" -o "$T/h.obj" --bulge 10
err_has "h.obj: vertex 3: coordinate .* beyond the float range OpenMesh reads" "beyond-float vertex named"
[ ! -e "$T/h.obj" ] && ok "no output beyond float range" || bad "wrote $T/h.obj"
expect 0 "conformal --help" "$ELSA" conformal --help
expect 0 "close-holes --help" "$ELSA" close-holes --help
expect 0 "elsa --help lists conformal" "$ELSA" --help
grep -q "close-holes" "$T/out" && ok "listed" || bad "not listed"

echo "$fails failures"
[ "$fails" -eq 0 ]
