#!/bin/sh
# The `elsa` dispatcher, `elsa info` and `elsa embed` on the command line:
# outputs, help, and every error path with its exit status (DESIGN.md 6).
# Usage: test_cli.sh PATH/TO/elsa
set -u
ELSA=$1
CLI_NAME=cli
. "$(dirname "$0")/../common/cli.sh"

# --- dispatcher ---------------------------------------------------------
expect 0 "elsa --help" "$ELSA" --help
has "$T/out" "usage: elsa" "help names the usage"
has "$T/out" "embed" "help lists embed"
expect 0 "elsa --version" "$ELSA" --version
has "$T/out" "^elsa [0-9]" "version line"
expect 1 "no command" "$ELSA"
expect 1 "unknown command" "$ELSA" frobnicate
has "$T/err" "'frobnicate' is not an elsa command" "unknown command named"
expect 0 "elsa help info" "$ELSA" help info
has "$T/out" "usage: elsa info" "help for a command"

# --- inputs ---------------------------------------------------------------
"$ELSA" synth icosahedron --format obj -q -o "$T/ico" || bad "synth icosahedron"
"$ELSA" synth bend --vertices 700 --steps 3 --angle 40 --format obj -q -o "$T/bend" || bad "synth bend"
"$ELSA" synth bend --vertices 700 --open --format off -q -o "$T/open" || bad "synth open bend"
cat >"$T/tet.off" <<'EOM'
OFF
4 4 0
1 1 1
1 -1 -1
-1 1 -1
-1 -1 1
3 0 1 2
3 0 3 1
3 0 2 3
3 1 3 2
EOM
cat >"$T/tet2.off" <<'EOM'
OFF
4 4 0
1 1 1
1 -1 -1
-1 1 -1
-1 -1 1
3 0 3 1
3 0 1 2
3 0 2 3
3 1 3 2
EOM
# three faces on one edge: refused, the edge named
cat >"$T/fin.off" <<'EOM'
OFF
5 3 0
0 0 0
1 0 0
0 1 0
0 -1 0
0 0 1
3 0 1 2
3 1 0 3
3 0 1 4
EOM

# --- info -----------------------------------------------------------------
expect 0 "info tetrahedron" "$ELSA" info "$T/tet.off"
has "$T/out" "V 4  E 6  F 4  components 1  boundary loops 0  genus 0  euler 2" "tetrahedron counts"
expect 0 "info --json" "$ELSA" info --json "$T/tet.off" "$T/ico/regular.obj"
has "$T/out" '"shared_connectivity": false' "json says the connectivity differs"
has "$T/out" '"E": 30' "json icosahedron edges"
expect 0 "info two icosahedra" "$ELSA" info "$T/ico/regular.obj" "$T/ico/pushed.obj"
has "$T/out" "all 2 files share one connectivity" "shared connectivity"
expect 0 "info reordered faces" "$ELSA" info "$T/tet.off" "$T/tet2.off"
has "$T/out" "differs from .*tet.off first at face 0" "first differing face named"
expect 0 "info open mesh" "$ELSA" info "$T/open/bend001.off"
has "$T/out" "boundary loops 1" "open mesh boundary loop"
expect 2 "info non-manifold" "$ELSA" info "$T/fin.off"
has "$T/err" "edge (0, 1)" "non-manifold edge named"
expect 4 "info missing file" "$ELSA" info "$T/nope.obj"
has "$T/err" "nope.obj" "missing file named"
expect 1 "info without files" "$ELSA" info
expect 1 "info bad option" "$ELSA" info --frob "$T/tet.off"

# --- embed ----------------------------------------------------------------
B="$T/bend/bend000.obj"; C="$T/bend/bend002.obj"
expect 0 "embed midpoint" "$ELSA" embed "$B" "$C" -o "$T/mid.obj"
has "$T/out" "closure energy" "embed reports closure energy"
has "$T/out" "max_rel" "embed reports max_rel"
[ -f "$T/mid.obj" ] && ok "midpoint written" || bad "no midpoint mesh"
expect 0 "info on the output" "$ELSA" info "$T/mid.obj" "$B"
has "$T/out" "share one connectivity" "output keeps the connectivity"
expect 0 "embed --json with weights" "$ELSA" embed "$B" "$C" --weights 0.25,0.75 --json -o "$T/w.ply"
has "$T/out" '"converged": true' "json converged"
has "$T/out" '"max_rel"' "json max_rel"
has "$T/out" '"halvings"' "json halved steps"
# lengths from a file: a mesh's own lengths give the mesh back
"$ELSA" embed "$C" "$C" --weights 0.5,0.5 --angles-out "$T/angles.txt" -q -o "$T/c2.obj" || bad "angles-out"
[ "$(wc -l <"$T/angles.txt")" -gt 100 ] && ok "angles written" || bad "angles file"
expect 0 "--angles from --angles-out" "$ELSA" embed "$C" "$C" --angles "$T/angles.txt" -q -o "$T/c3.obj"
awk 'BEGIN{d=0} !d && $1 != "nan" {print "nan"; d=1; next} {print}' "$T/angles.txt" >"$T/a_nan.txt"
expect 2 "--angles: NaN on an interior edge" "$ELSA" embed "$C" "$C" --angles "$T/a_nan.txt" -o "$T/c4.obj"
err_has "interior edge [0-9]*): angle nan missing" "the NaN edge named"
awk 'BEGIN{d=0} !d && $1 != "nan" {print "1e300"; d=1; next} {print}' "$T/angles.txt" >"$T/a_big.txt"
expect 2 "--angles: an angle of 1e300" "$ELSA" embed "$C" "$C" --angles "$T/a_big.txt" -o "$T/c4.obj"
err_has "beyond +-1000 rad" "the huge angle named"
[ -e "$T/c4.obj" ] && bad "refused angles wrote a mesh" || ok "nothing written on refused angles"
# a mesh's own lengths (exported from a store) give the mesh back
"$ELSA" import -q -o "$T/c.h5" "$C" || bad "import"
expect 0 "info on a one-row store" "$ELSA" info "$T/c.h5"
has "$T/out" "N 1 shape  V" "one shape, singular"
"$ELSA" export "$T/c.h5" --lengths --row 0 -o "$T/len.txt" || bad "export lengths"
expect 0 "embed --lengths (own lengths)" "$ELSA" embed --lengths "$T/len.txt" "$C" -o "$T/own.obj"
has "$T/out" "converged" "own lengths converge"
# nearly realisable lengths (0.03% off): auto leaves them (max_rel < 1e-3), --polish on polishes
awk '{printf "%.17g\n", $1 * (1 + 0.0003 * sin(NR * 1.7))}' "$T/len.txt" >"$T/near.txt"
expect 0 "embed nearly realisable, polish auto" "$ELSA" embed --lengths "$T/near.txt" "$C" --json -o "$T/near_auto.obj"
has "$T/out" '"polished": false' "auto: no polish below 1e-3"
expect 0 "embed nearly realisable, polish on" "$ELSA" embed --lengths "$T/near.txt" "$C" --polish on --json -o "$T/near_on.obj"
has "$T/out" '"polished": true' "--polish on polishes"
has "$T/out" '"max_rel": [0-9.]*e-05' "--polish on: max_rel below 1e-4"
head -n 5 "$T/len.txt" >"$T/short.txt"
expect 2 "wrong length count" "$ELSA" embed --lengths "$T/short.txt" "$C" -o "$T/bad.obj"
has "$T/err" "5 lengths, but" "length count named"
sed '3s/.*/-1/' "$T/len.txt" >"$T/neg.txt"
expect 2 "non-positive length" "$ELSA" embed --lengths "$T/neg.txt" "$C" -o "$T/bad.obj"
has "$T/err" "edge 2" "bad edge named"
sed '3s/.*/nan/' "$T/len.txt" >"$T/nan.txt"
expect 2 "NaN length" "$ELSA" embed --lengths "$T/nan.txt" "$C" -o "$T/bad.obj"
sed '3s/.*/5/' "$T/len.txt" >"$T/tri.txt"
expect 2 "triangle inequality" "$ELSA" embed --lengths "$T/tri.txt" "$C" -o "$T/bad.obj"
has "$T/err" "triangle inequality" "violated inequality reported"
has "$T/err" "face " "violating face named"
sed '3s/.*/abc/' "$T/len.txt" >"$T/txt.txt"
expect 2 "not a number" "$ELSA" embed --lengths "$T/txt.txt" "$C" -o "$T/bad.obj"
has "$T/err" "line 3" "bad line named"
[ -f "$T/bad.obj" ] && bad "output written on bad input" || ok "nothing written on bad input"
expect 2 "connectivity mismatch" "$ELSA" embed "$B" "$T/ico/regular.obj" -o "$T/bad.obj"
has "$T/err" "regular.obj" "mismatching file named"
expect 4 "missing lengths file" "$ELSA" embed --lengths "$T/none.txt" "$C" -o "$T/bad.obj"
expect 1 "weights do not sum to 1" "$ELSA" embed "$B" "$C" --weights 0.5,0.6 -o "$T/bad.obj"
has "$T/err" "elsa embed: --weights: combine: weights sum to 1.1, not 1" "weight sum reported, once"
expect 1 "weights count" "$ELSA" embed "$B" "$C" --weights 1 -o "$T/bad.obj"
expect 1 "no output" "$ELSA" embed "$B" "$C"
expect 4 "--angles-out in a missing folder" "$ELSA" embed "$B" "$C" -o "$T/e_first.obj" --angles-out "$T/none/a.txt"
[ -e "$T/e_first.obj" ] && bad "mesh left by a failed run" || ok "no mesh left by a failed run"
cp "$B" "$T/b_copy.obj"
expect 1 "embed -o an input mesh" "$ELSA" embed "$T/b_copy.obj" "$C" -o "$T/b_copy.obj"
cmp -s "$B" "$T/b_copy.obj" && ok "input mesh untouched" || bad "input mesh overwritten"
expect 1 "import --force -o an input mesh" "$ELSA" import --force -o "$T/b_copy.obj" "$T/b_copy.obj" "$C"
cmp -s "$B" "$T/b_copy.obj" && ok "input mesh not replaced by a store" || bad "input mesh replaced"
expect 1 "unknown output format" "$ELSA" embed "$B" "$C" -o "$T/x.xyz"
expect 1 "bad solver" "$ELSA" embed "$B" "$C" --solver magic -o "$T/bad.obj"
expect 1 "negative repairs" "$ELSA" embed "$B" "$C" --repair -1 -o "$T/bad.obj"
has "$T/err" "--repair needs an integer from 0 to 100" "repair count named"
expect 1 "repairs not a number" "$ELSA" embed "$B" "$C" --repair two -o "$T/bad.obj"
# a compromise: the repairs are tried and none is kept
expect 0 "embed midpoint with repairs" "$ELSA" embed "$B" "$C" --repair 2 --json -o "$T/mid_r.obj"
has "$T/out" '"repairs": 0' "json repairs"
has "$T/out" '"closure_energy_unrepaired"' "json energy before the repairs"
expect 1 "one mesh, no lengths" "$ELSA" embed "$B" -o "$T/bad.obj"
# store rows as inputs, as interp takes them: the same midpoint as from the files
"$ELSA" import -q -o "$T/bc.h5" "$B" "$C" || bad "import B C"
expect 0 "embed store rows by name" "$ELSA" embed "$T/bc.h5:bend000" "$T/bc.h5:bend002" --json -o "$T/mid_rows.obj"
has "$T/out" '"converged": true' "rows: converged"
expect 0 "embed store rows by #index" "$ELSA" embed "$T/bc.h5:#0" "$T/bc.h5:#1" -q -o "$T/mid_idx.obj"
cmp -s "$T/mid_rows.obj" "$T/mid_idx.obj" && ok "rows by name and by index agree" || bad "rows by name and index differ"
expect 0 "embed file and row" "$ELSA" embed "$B" "$T/bc.h5:#1" -q -o "$T/mid_mix.obj"
expect 0 "embed --lengths with a store row" "$ELSA" embed --lengths "$T/len.txt" "$T/c.h5:#0" -q -o "$T/own_row.obj"
expect 2 "embed: no such row" "$ELSA" embed "$T/bc.h5:nope" "$C" -o "$T/bad.obj"
err_has "no row named 'nope'" "missing row named"
expect 2 "embed: row index out of range" "$ELSA" embed "$T/bc.h5:#2" "$C" -o "$T/bad.obj"
err_has "no row #2 (the store has 2 rows)" "row range named"
expect 1 "embed -o a store (not a mesh format)" "$ELSA" embed "$T/bc.h5:#0" "$C" -o "$T/bc.h5"
[ -f "$T/bad.obj" ] && bad "output written for a bad row" || ok "nothing written for a bad row"
# a solve stopped after one iteration has not converged: exit 3; written
# unless --strict
expect 3 "not converged" "$ELSA" embed "$B" "$C" --max-iterations 1 --polish off -o "$T/nc.obj"
has "$T/err" "did not converge" "non-convergence said"
[ -f "$T/nc.obj" ] && ok "non-converged mesh still written" || bad "non-converged mesh missing"
expect 3 "not converged, strict" "$ELSA" embed "$B" "$C" --max-iterations 1 --polish off --strict -o "$T/st.obj"
[ -f "$T/st.obj" ] && bad "--strict wrote the mesh" || ok "--strict wrote nothing"
expect 0 "embed with lbfgs" "$ELSA" embed "$B" "$C" --solver lbfgs -q -o "$T/lb.obj"
expect 4 "unwritable output" "$ELSA" embed "$B" "$C" -q -o "$T/no/such/dir/out.obj"
ls "$T" | grep -q 'tmp' && bad "temporary file left behind" || ok "no temporary files left"

# --- progress: lines with --progress, a bar on a terminal, nothing with -q ---
expect 0 "embed --progress" "$ELSA" embed "$B" "$C" -o "$T/prog.obj" --progress
err_has "^elsa embed: 0/1, [0-9.]* s: embedding [0-9]* vertices$" "embed: a line for the step"
err_has "^elsa embed: done, [0-9.]* s$" "embed: done"
expect 0 "import --progress" "$ELSA" import -o "$T/prog.h5" "$T/bend" --progress
err_has "^elsa import: 1/3, [0-9.]* s$" "import: the first mesh"
err_has "^elsa import: done" "import: done"
expect 0 "render --progress" "$ELSA" render "$B" "$C" --grid 2x1 -o "$T/prog.png" --progress
err_has "^elsa render: 2/3, [0-9.]* s: drawing 2 meshes$" "render: reading, then drawing"
expect 0 "--progress after -- is an argument" "$ELSA" info -- "$B"
if command -v script >/dev/null 2>&1; then
    script -qec "$ELSA embed $B $C -o $T/tty.obj" /dev/null >"$T/tty.txt" 2>&1
    grep -q "embed \[\.*\] 0/1" "$T/tty.txt" && grep -q "embed done" "$T/tty.txt" \
        && ok "a bar on a terminal" || { bad "no bar on a terminal"; od -c "$T/tty.txt" | head; }
    script -qec "$ELSA embed $B $C -q -o $T/tty.obj" /dev/null >"$T/tty.txt" 2>&1
    [ -s "$T/tty.txt" ] && bad "-q on a terminal printed: $(cat "$T/tty.txt")" || ok "-q: no bar"
else
    echo "skipped: the terminal bar (no script(1))"
fi

# --- options: long options match exactly, in every command ------------------
# For each command, every long option its --help lists: the option without
# its last letter (unless that is an option too) is refused as a usage
# error naming it, before any work; so is an unknown option.
cmds=$("$ELSA" --help | awk '/^commands:/ {c = 1; next} c && /^  [a-z]/ {print $1}')
[ "$(echo "$cmds" | wc -w)" -ge 18 ] && ok "command list from elsa --help" || bad "command list: $cmds"
n_prefix=0
for cmd in $cmds; do
    "$ELSA" "$cmd" --help >"$T/help.txt" 2>&1 || { bad "$cmd --help"; continue; }
    opts=$(grep -o -- '--[a-z][a-z0-9-]*' "$T/help.txt" | sort -u)
    for o in $opts; do
        p=${o%?}
        [ ${#p} -le 3 ] && continue
        echo "$opts" | grep -qx -- "$p" && continue
        pre=; [ "$cmd" = synth ] && pre=faces # synth takes its kind first
        "$ELSA" "$cmd" $pre "$p" x >"$T/out" 2>"$T/err"
        rc=$?
        n_prefix=$((n_prefix + 1))
        if [ "$rc" -ne 1 ] || ! grep -q -- "unknown option '$p'" "$T/err"; then
            bad "elsa $cmd $p: exit $rc, wanted 1 naming '$p'"; cat "$T/err"
        fi
    done
    expect 1 "elsa $cmd --no-such-option" "$ELSA" "$cmd" $pre --no-such-option
    err_has "'--no-such-option'" "$cmd: the unknown option named"
done
[ "$n_prefix" -gt 150 ] && ok "$n_prefix abbreviated options refused" || bad "only $n_prefix abbreviations tried"
# the case that matters: pca --mode 3 does not replace a model as --modes 3
expect 1 "pca --mode 3 (an abbreviation)" "$ELSA" pca "$T/c.h5" --mode 3
err_has "unknown option '--mode' (long options are not abbreviated: --modes?)" "the full name suggested"
expect 1 "--modes=3 in full is fine, --mod=3 is not" "$ELSA" pca "$T/c.h5" --mod=3
err_has "unknown option '--mod'" "abbreviation with = named without its value"
expect 1 "a missing argument" "$ELSA" pca "$T/c.h5" --modes
err_has "option '--modes' lacks its argument" "missing argument named"
expect 1 "an argument to a flag" "$ELSA" info --json=yes "$T/tet.off"
err_has "option '--json' takes no argument" "extra argument named"
expect 1 "an unknown short option" "$ELSA" info -Z "$T/tet.off"
err_has "unknown option '-Z'" "short option named"
expect 1 "a short option without its argument" "$ELSA" embed "$B" -o
err_has "option '-o' lacks its argument" "short option's argument missing"
expect 1 "an ambiguous abbreviation" "$ELSA" embed "$B" "$C" --angle x -o "$T/bad.obj"
err_has "unknown option '--angle' (long options are not abbreviated: --angles, --angles-out?)" "both candidates named"

echo "$fails failed"
[ "$fails" -eq 0 ]
