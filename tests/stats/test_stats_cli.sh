#!/bin/sh
# The statistics commands (elsa mean, pca, project, walk, dist, expr,
# compare): outputs, results read back from the store, and every bad-input
# path with its exit status (DESIGN.md section 6: 0 ok, 1 usage, 2 bad
# input, 3 numerical, 4 I/O).  Usage: test_stats_cli.sh PATH/TO/elsa
set -u
ELSA=$1
CLI_NAME=stats-cli
. "$(dirname "$0")/../common/cli.sh"
export OPENBLAS_NUM_THREADS=1

"$ELSA" synth faces --subjects 5 --vertices 300 --seed 4 -q -o "$T/faces" || { echo "FAIL: synth"; exit 1; }
# s0004 loses its happy face: expr must skip it and say so
rm "$T/faces/s0004_happy.ply"
grep -v '^s0004_happy,' "$T/faces/labels.csv" > "$T/labels.csv"
"$ELSA" import -q -o "$T/space.h5" --labels "$T/labels.csv" "$T/faces" || { echo "FAIL: import"; exit 1; }
S=$T/space.h5
# a write failing mid-import (a file size limit: EFBIG, as a full disk gives ENOSPC): exit 4, one
# line naming the system's reason (HDF5's report spans lines), nothing left behind
mkdir "$T/small"
( trap '' XFSZ; ulimit -f 64; exec "$ELSA" import -o "$T/small/s.h5" "$T/faces" ) >"$T/out" 2>"$T/err"
rc=$?
[ $rc -eq 4 ] && ok "import over a size limit: exit 4" || bad "import over a size limit: exit $rc"
[ "$(wc -l <"$T/err")" -eq 1 ] && grep -q "File too large)$" "$T/err" && ok "one line with the reason" \
    || { bad "size-limit message"; cat "$T/err"; }
[ -z "$(ls -A "$T/small")" ] && ok "nothing left after the failed import" || bad "left: $(ls -A "$T/small")"

for c in mean pca project walk dist expr compare; do
    expect 0 "$c --help" "$ELSA" $c --help
    out_has "usage: elsa $c" "$c --help text"
done

# mean: stored and embedded
expect 0 "mean of the neutral faces" "$ELSA" mean "$S" --where expression=neutral -o "$T/mean.obj"
exists "$T/mean.obj" "mean mesh written"
out_has "/results/mean-expression=neutral" "mean result name"
out_has "nearest row: s[0-9]*_neutral (row [0-9]*)" "nearest row named"
expect 0 "mean --json" "$ELSA" mean "$S" --json --no-store
json_ok "mean --json"
expect 0 "export the stored mean" "$ELSA" export "$S" --result mean-expression=neutral/lengths -o "$T/mean.txt"
exists "$T/mean.txt" "stored mean read back"

# pca: stored; project reads it back
expect 0 "pca" "$ELSA" pca "$S" --modes 4
out_has "stored: /results/pca" "pca stored"
expect 0 "pca --json, scale-normalised" "$ELSA" pca "$S" --scale-normalise --json
json_ok "pca --json"
expect 0 "pca --method covariance --no-store" "$ELSA" pca "$S" --method covariance --modes 3 --no-store -q
expect 0 "project scores" "$ELSA" project "$S" --modes 3 -o "$T/scores.csv"
head -1 "$T/scores.csv" | grep -q '^name,.*expression.*,in_model,s1,s2,s3,residual$' \
    && ok "scores header" || { bad "scores header"; head -1 "$T/scores.csv"; }
[ "$(wc -l < "$T/scores.csv")" -eq 15 ] && ok "14 rows of scores" || bad "score row count"
expect 0 "project a new mesh" "$ELSA" project "$S" --modes 2 -o "$T/s2.csv" "$T/faces/s0004_angry.ply"
grep -q "s0004_angry.ply" "$T/s2.csv" && ok "new mesh projected" || bad "new mesh missing"
# every input is checked before the first line of output, stdout included
"$ELSA" synth icosahedron --format obj -q -o "$T/ico" || bad "synth icosahedron"
expect 2 "project a mesh of another connectivity (stdout)" "$ELSA" project "$S" --modes 2 "$T/faces/s0004_angry.ply" "$T/ico/regular.obj"
err_has "regular.obj: has V 12 F 20, the store has V" "the mesh and both counts named"
[ ! -s "$T/out" ] && ok "nothing on stdout before the refusal" || { bad "stdout written: $(wc -l < "$T/out") lines"; }
expect 2 "project a mesh of another connectivity (-o)" "$ELSA" project "$S" --modes 2 -o "$T/s3.csv" "$T/ico/regular.obj"
[ ! -e "$T/s3.csv" ] && ok "no scores file" || bad "scores file written"
expect 4 "project a missing mesh" "$ELSA" project "$S" --modes 2 "$T/none.obj"
[ ! -s "$T/out" ] && ok "nothing on stdout for a missing mesh" || bad "stdout written for a missing mesh"
expect 0 "project --quality --json" "$ELSA" project "$S" --modes 3 --quality --json --quality-output "$T/q.csv"
json_ok "quality --json"
exists "$T/q.csv" "quality CSV"
# --embed: the projection of a held mesh realised as a target of the model's rows
expect 0 "project --embed" "$ELSA" project "$S" --modes 3 -o "$T/pe.csv" \
    "$T/faces/s0004_angry.ply" --embed "$T/proj.obj"
exists "$T/proj.obj" "the projection's mesh written"
out_has "s0004_angry.ply -> $T/proj.obj: closure energy" "its quality reported"
out_has "outside " "its plausibility reported"
expect 0 "project --embed with a pattern" "$ELSA" project "$S" --modes 3 -o "$T/pe2.csv" \
    "$T/faces/s0004_angry.ply" "$T/faces/s0003_happy.ply" --embed "$T/proj_%d.obj"
exists "$T/proj_1.obj" "the second projection written"
expect 1 "project --embed without meshes" "$ELSA" project "$S" --embed "$T/p.obj" -o "$T/x.csv"
expect 1 "project --embed of two meshes to one file" "$ELSA" project "$S" -o "$T/x.csv" \
    "$T/faces/s0004_angry.ply" "$T/faces/s0003_happy.ply" --embed "$T/p.obj"
expect 1 "project --embed to an unknown format" "$ELSA" project "$S" -o "$T/x.csv" \
    "$T/faces/s0004_angry.ply" --embed "$T/p.xyz"
expect 1 "project --embed over its input mesh" "$ELSA" project "$S" -o "$T/x.csv" \
    "$T/faces/s0004_angry.ply" --embed "$T/faces/s0004_angry.ply"
expect 1 "project --modes beyond the model" "$ELSA" project "$S" --modes 9 -o "$T/x.csv"
err_has "has 4 modes" "names the model's modes"

# walk
expect 0 "walk mode 1" "$ELSA" walk "$S" --mode 1 --sigmas -1:1:3 -o "$T/walk_%d.obj" --report "$T/walk.csv"
exists "$T/walk_2.obj" "walk meshes written"
[ "$(wc -l < "$T/walk.csv")" -eq 4 ] && ok "walk report rows" || bad "walk report rows"
expect 0 "walk --coeffs" "$ELSA" walk "$S" --coeffs "1:1.5,2:-1" -o "$T/c.obj" --json
json_ok "walk --json"
expect 2 "walk far outside the valid set" "$ELSA" walk "$S" --mode 1 --sigmas 200:200:1 -o "$T/far_%d.obj"
err_has "leave the valid set" "says the lengths are invalid"
err_has "violate the triangle inequality\|<= 0" "says how far outside"
[ ! -e "$T/far_0.obj" ] && ok "nothing written when refused" || bad "refused walk wrote a mesh"
"$ELSA" walk "$S" --mode 1 --sigmas 200:200:1 -o "$T/shr_%d.obj" --shrink >"$T/out" 2>"$T/err"
rc=$?; [ $rc -eq 0 ] || [ $rc -eq 3 ] && ok "walk --shrink (exit $rc)" || { bad "walk --shrink exit $rc"; cat "$T/err"; }
err_has "step shrunk" "shrink reported"
"$ELSA" walk "$S" --mode 1 --sigmas 200:200:1 -o "$T/clp_%d.obj" --clamp >"$T/out" 2>"$T/err"
rc=$?; [ $rc -eq 0 ] || [ $rc -eq 3 ] && ok "walk --clamp (exit $rc)" || { bad "walk --clamp exit $rc"; cat "$T/err"; }
err_has "clamped" "clamp reported"
# a walk far along a mode, clamped: the solves stop, but the meshes fold and
# miss their lengths many times over -- numerical failures (exit 3), and
# --strict writes only the good ones
expect 3 "walk --clamp far out: exit 3" "$ELSA" walk "$S" --mode 1 --sigmas -40:40:3 -o "$T/wf_%d.obj" --clamp --strict -q
err_has "embeddings failed (the first misses edge [0-9]* by" "the failure says why"
[ ! -e "$T/wf_0.obj" ] && ok "a failed walk mesh withheld (--strict)" || bad "failed walk mesh written under --strict"
[ -e "$T/wf_1.obj" ] && ok "the mean (0 sd) still written" || bad "the good walk mesh missing"
expect 3 "expr scaled far out, clamped: exit 3" "$ELSA" expr "$S" --from neutral --to happy --scale -100 --clamp -o "$T/xf.obj" --no-store -q
err_has "the embedding misses edge [0-9]* by" "expr failure says why"
expect 1 "bad --sigmas" "$ELSA" walk "$S" --mode 1 --sigmas 1:2 -o "$T/w_%d.obj"
expect 1 "bad --coeffs" "$ELSA" walk "$S" --coeffs "1=2" -o "$T/w.obj"
expect 1 "--coeffs with a mode twice" "$ELSA" walk "$S" --coeffs "1:1,1:2" -o "$T/w.obj"
expect 1 "mode out of range" "$ELSA" walk "$S" --mode 9 -o "$T/w_%d.obj"
expect 1 "several shapes need a pattern" "$ELSA" walk "$S" --mode 1 -o "$T/w.obj"
expect 1 "--clamp with --shrink" "$ELSA" walk "$S" --mode 1 --clamp --shrink -o "$T/w_%d.obj"

# dist
expect 0 "dist" "$ELSA" dist "$S" --scale-normalise -o "$T/dist.csv" --nearest 2 --nearest-output "$T/nn.csv" --store
[ "$(wc -l < "$T/dist.csv")" -eq 15 ] && ok "dist rows" || bad "dist rows"
[ "$(wc -l < "$T/nn.csv")" -eq 29 ] && ok "nearest rows" || bad "nearest rows"
expect 1 "dist --nearest too many" "$ELSA" dist "$S" --nearest 14 -o "$T/d.csv"
expect 1 "dist without output" "$ELSA" dist "$S"
expect 1 "dist --no-store (stores only with --store)" "$ELSA" dist "$S" --no-store -o "$T/d2.csv"
expect 1 "dist --strict (no mesh)" "$ELSA" dist "$S" --strict -o "$T/d2.csv"
expect 1 "pca --strict (no mesh)" "$ELSA" pca "$S" --strict --no-store
# an output that is an input, or in a folder that is not there: refused before any work
cp "$S" "$T/copy.h5"
expect 1 "dist -o the store itself" "$ELSA" dist "$T/copy.h5" -o "$T/copy.h5"
expect 0 "the store survives" "$ELSA" info "$T/copy.h5"
ln -s "$T/copy.h5" "$T/link.h5"
expect 1 "dist -o a link to the store" "$ELSA" dist "$T/copy.h5" -o "$T/link.h5"
expect 1 "walk --report the store" "$ELSA" walk "$T/copy.h5" --mode 1 --sigmas -1:1:3 -o "$T/wr_%d.obj" --report "$T/copy.h5" -q
expect 1 "two outputs, one file by two names" "$ELSA" dist "$S" -o "$T/twice.csv" --nearest 2 --nearest-output "$T/./twice.csv"
"$ELSA" export "$S" --row 0 --lengths -o - >/dev/full 2>"$T/err"
[ $? -eq 4 ] && ok "export to a full stdout: exit 4" || bad "export to /dev/full: not exit 4"
ln -s "$T/target.txt" "$T/lnk.txt"
expect 0 "export through a link" "$ELSA" export "$S" --row 0 --lengths -o "$T/lnk.txt"
[ -L "$T/lnk.txt" ] && [ -s "$T/target.txt" ] && ok "the link kept, its target written" || bad "link replaced"
expect 1 "two outputs, one file" "$ELSA" dist "$S" -o "$T/same.csv" --nearest 2 --nearest-output "$T/same.csv"
expect 4 "dist --nearest-output in a missing folder" "$ELSA" dist "$S" -o "$T/d_first.csv" --nearest 2 --nearest-output "$T/none/n.csv"
[ -e "$T/d_first.csv" ] && bad "first output left by a failed run" || ok "no first output left"
expect 1 "project -o the store" "$ELSA" project "$T/copy.h5" -o "$T/copy.h5"
expect 4 "project --quality-output in a missing folder" "$ELSA" project "$S" -o "$T/p_first.csv" --quality --quality-output "$T/none/q.csv"
[ -e "$T/p_first.csv" ] && bad "project output left by a failed run" || ok "no project output left"
expect 1 "compare --edge-output the store" "$ELSA" compare "$T/copy.h5" --edge-output "$T/copy.h5"
expect 1 "procrustes -o the store" "$ELSA" procrustes "$T/copy.h5" -o "$T/copy.h5" --no-gpa
expect 1 "export --lengths -o the store" "$ELSA" export "$T/copy.h5" --row 0 --lengths -o "$T/copy.h5"
expect 0 "the store survives them all" "$ELSA" info "$T/copy.h5"
expect 1 "export --binary to OBJ" "$ELSA" export "$S" --row 0 -b -o "$T/x.obj"

# expr: s0004 lacks happy
expect 0 "expr neutral -> happy" "$ELSA" expr "$S" --from neutral --to happy -o "$T/happy.obj"
err_has "s0004 (no 'happy' row)" "skipped subject listed"
exists "$T/happy.obj" "expression mesh"
expect 0 "expr on one subject" "$ELSA" expr "$S" --from neutral --to happy --subject s0004 -o "$T/s4.obj" --json
json_ok "expr --json"
expect 2 "expr unknown subject" "$ELSA" expr "$S" --from neutral --to happy --subject s9 -o "$T/x.obj"
expect 2 "expr unknown value" "$ELSA" expr "$S" --from neutral --to sleepy
err_has "sleepy" "names the value"
expect 2 "expr unknown pair-by" "$ELSA" expr "$S" --from neutral --to happy --pair-by person
expect 1 "expr without --to" "$ELSA" expr "$S" --from neutral
expect 2 "expr far outside" "$ELSA" expr "$S" --from neutral --to happy --scale 80 -o "$T/x.obj" --no-store
err_has "leave the valid set" "expr says invalid"

# compare
expect 0 "compare" "$ELSA" compare "$S" --permutations 99 --edge-output "$T/e.csv" --procrustes-output "$T/p.csv"
out_has "spearman" "compare summary"
exists "$T/p.csv" "procrustes matrix"
expect 0 "compare --json" "$ELSA" compare "$S" --permutations 9 --json --type rms --no-scale-normalise
json_ok "compare --json"
expect 1 "compare bad type" "$ELSA" compare "$S" --type wobbly
expect 2 "compare too few rows" "$ELSA" compare "$S" --where subject=s0004

# --by LABEL: retrieval scores of each distance (14 rows: s0004 has 2)
expect 0 "compare --by subject --by expression" "$ELSA" compare "$S" --permutations 9 --by subject \
    --by expression --by-output "$T/ret.csv" --json
json_ok "compare --by --json"
out_has '"retrieval": \[{"by": "subject", "values": 5, "rows": 14, "queries": 14, "singletons": 0, "chance": 0.142857143' \
    "chance by subject: (12 x 2/13 + 2 x 1/13) / 14"
out_has '"distance": "procrustes", "name": "full Procrustes", "nn_same": ' "procrustes scored"
[ "$(wc -l < "$T/ret.csv")" -eq 5 ] && ok "retrieval CSV: header and 2 labels x 2 distances" || bad "ret.csv lines"
has "$T/ret.csv" "^name,by,distance,nn_same,map,chance,within,between,ratio,queries$" "retrieval CSV header"
has "$T/ret.csv" "^expression: edge,expression,edge,[0-9.]*,[0-9.]*,0.285714286," "expression chance (5 x 4 + 4 x 3 + 5 x 4) / (14 x 13)"
expect 0 "compare --by, text" "$ELSA" compare "$S" --permutations 9 --by subject
out_has "retrieval by subject: 5 values, 14 queries; chance 14.3%" "text header of the table"
out_has "full Procrustes  *[0-9.]*%  [0-9.]*  [0-9.]*" "a row per distance"
expect 0 "dist --by alone" "$ELSA" dist "$S" -s --by expression --by-output "$T/dret.csv"
out_has "edge lengths (scale-normalised)" "dist scores its distance"
exists "$T/dret.csv" "dist --by-output"
expect 0 "dist --by with -o and --json" "$ELSA" dist "$S" --by subject -o "$T/dby.csv" --json
json_ok "dist --by --json"
out_has '"retrieval": \[{"by": "subject"' "dist JSON retrieval"
expect 2 "compare --by an unknown label" "$ELSA" compare "$S" --by colour --by-output "$T/no.csv" \
    --edge-output "$T/no_e.csv"
err_has "no label 'colour' (labels: " "unknown --by label named"
[ -e "$T/no.csv" ] || [ -e "$T/no_e.csv" ] && bad "outputs written after a bad --by" || ok "nothing written"
expect 2 "--by a label of distinct values" "$ELSA" dist "$S" --where expression=neutral --by subject \
    -o "$T/no_d.csv"
err_has "label 'subject': no value is shared by two of the 5 selected rows" "nothing to retrieve"
[ -e "$T/no_d.csv" ] && bad "dist wrote its matrix after a bad --by" || ok "no matrix written"
expect 1 "--by-output without --by" "$ELSA" compare "$S" --by-output "$T/no.csv"
expect 1 "--by twice" "$ELSA" dist "$S" --by subject --by subject
expect 1 "--by KEY=VALUE" "$ELSA" dist "$S" --by subject=s0001
expect 1 "--by-output over the store" "$ELSA" compare "$S" --by subject --by-output "$S"

# real faces (the ICT model shipped with elsa): 6 subjects x neutral/happy/angry.  With all 30
# identity modes the subjects differ far more than the expressions: both distances find the
# same subject every time; with 3 modes the expressions dominate
for ids in 30 3; do
    "$ELSA" synth ict --subjects 6 --identities $ids -q -o "$T/ict$ids" \
        && "$ELSA" import -q -o "$T/ict$ids.h5" --labels "$T/ict$ids/labels.csv" "$T/ict$ids" \
        || bad "ICT store with $ids identity modes"
    expect 0 "compare --by on ICT faces ($ids identity modes)" "$ELSA" compare "$T/ict$ids.h5" \
        --by subject --by expression --permutations 9 --by-output "$T/ict$ids.csv"
    sed -n '/retrieval by/,/Procrustes  /p' "$T/out"
done
has "$T/ict30.csv" "^subject: edge,subject,edge,1,1," "30 modes: edge lengths find the same subject every time"
has "$T/ict30.csv" "^subject: procrustes,subject,procrustes,1,1," "30 modes: so does Procrustes"

# progress on stderr: lines with --progress (stderr is no terminal here), none with -q
expect 0 "walk --progress" "$ELSA" walk "$S" --mode 1 --sigmas -1:1:3 -o "$T/pw_%d.obj" --progress
err_has "^elsa walk: 0/3, [0-9.]* s: embedding $T/pw_0.obj$" "a line before the first mesh"
err_has "^elsa walk: 2/3, [0-9.]* s: embedding $T/pw_2.obj$" "a line before the last mesh"
err_has "^elsa walk: done, [0-9.]* s$" "the last line says done"
out_has "pw_1.obj (+0 sd)" "the report still on stdout"
grep -q "elsa walk: [0-9]/3" "$T/out" && bad "progress on stdout" || ok "no progress on stdout"
expect 0 "walk without --progress" "$ELSA" walk "$S" --mode 1 --sigmas -1:1:3 -o "$T/pw_%d.obj"
grep -q "^elsa walk: [0-9]" "$T/err" && bad "progress without --progress off a terminal" \
    || ok "no progress lines unless asked"
expect 0 "walk --progress -q" "$ELSA" walk "$S" --mode 1 --sigmas -1:1:3 -o "$T/pw_%d.obj" --progress -q
[ -s "$T/err" ] && { bad "-q did not silence the progress"; cat "$T/err"; } || ok "-q silences the progress"
expect 0 "mean --progress" "$ELSA" mean "$S" -o "$T/pmean.obj" --no-store --progress
err_has "^elsa mean: 0/2, [0-9.]* s: mean of 14 rows$" "mean: the mean step"
err_has "^elsa mean: 1/2, [0-9.]* s: embedding $T/pmean.obj$" "mean: the embedding step"
expect 0 "expr --progress" "$ELSA" expr "$S" --from neutral --to happy -o "$T/pexpr.obj" --no-store --progress
err_has "^elsa expr: 1/2, [0-9.]* s: embedding" "expr: the embedding step"
expect 0 "compare --progress" "$ELSA" compare "$S" --permutations 9 -q --progress
[ -s "$T/err" ] && bad "compare -q --progress printed" || ok "compare -q silent"
expect 0 "compare --progress" "$ELSA" compare "$S" --permutations 9 --json --progress
json_ok "compare --json with --progress"
err_has "^elsa compare: 1/17, [0-9.]* s: reading positions$" "compare: reading the positions"
err_has "^elsa compare: 15/17, [0-9.]* s: full Procrustes distances$" "compare: the Procrustes step"
expect 0 "pca --progress" "$ELSA" pca "$S" --no-store --progress
err_has "^elsa pca: done" "pca progress"
expect 0 "dist --progress" "$ELSA" dist "$S" -o "$T/pd.csv" --progress
err_has "^elsa dist: 0/2, [0-9.]* s: distances of 14 rows$" "dist progress"
expect 0 "project --progress" "$ELSA" project "$S" --modes 2 -o "$T/pp.csv" --quality --progress
err_has "^elsa project: 1/2, [0-9.]* s: compactness" "project: the quality step"
expect 1 "--progres (an abbreviation)" "$ELSA" walk "$S" --mode 1 -o "$T/pw_%d.obj" --progres
err_has "unknown option '--progres'" "abbreviation of --progress refused"
expect 4 "a failing command under --progress" "$ELSA" walk "$T/absent.h5" --mode 1 -o "$T/w_%d.obj" --progress
err_has "absent.h5: cannot open" "its one-line error"

# leave-out workflows: --except, alone and with --where, in every command that selects rows
expect 0 "mean --except a subject" "$ELSA" mean "$S" --except subject=s0004 --json --no-store
out_has '"where": "subject!=s0004", "rows": 12' "12 of the 14 rows without s0004"
expect 0 "mean --where and --except" "$ELSA" mean "$S" --where expression=neutral --except subject=s0000,s0001 -q
expect 0 "the stored name" "$ELSA" info "$S"
out_has "mean-expression=neutral;subject!=s0000,s0001: bending \[[0-9]*\], lengths \[[0-9]*\], rows \[3\]" "3 rows, the selection in the name"
expect 0 "pca holding a subject out" "$ELSA" pca "$S" --except subject=s0000 --modes 3
out_has "stored: /results/pca-subject!=s0000" "pca stored under the selection"
expect 0 "project with the held-out model" "$ELSA" project "$S" --except subject=s0000 --modes 2 -o "$T/held.csv"
[ "$(grep -c '^s0000_.*,0,[^,]*,[^,]*,[^,]*$' "$T/held.csv")" -eq 3 ] && ok "s0000's rows not in the model" \
    || { bad "in_model of held-out rows"; cat "$T/held.csv"; }
[ "$(grep -c ',1,[^,]*,[^,]*,[^,]*$' "$T/held.csv")" -eq 11 ] && ok "the other 11 rows in the model" || bad "in_model of the others"
expect 0 "walk the held-out model" "$ELSA" walk "$S" --except subject=s0000 --coeffs 1:0.5 -q -o "$T/held_w.obj"
expect 0 "dist --except" "$ELSA" dist "$S" --except expression=angry -o "$T/d_noangry.csv" -q
[ "$(wc -l < "$T/d_noangry.csv")" -eq 10 ] && ok "9 rows and a header without the angry faces" || bad "dist --except rows"
expect 0 "compare --except" "$ELSA" compare "$S" --except subject=s0004 --permutations 9 -q
expect 0 "expr learnt without s0001, given to s0001" "$ELSA" expr "$S" --from neutral --to happy --except subject=s0001 --subject s0001 -o "$T/e_held.obj" --json
out_has '"where": \["subject!=s0001"\], "subjects": 3' "3 subjects (s0004 lacks happy, s0001 held out)"
out_has '"result": "expr-neutral-happy-subject!=s0001"' "the selection in the expr result name"
exists "$T/e_held.obj" "the held-out subject's expression written"
expect 0 "expr --where" "$ELSA" expr "$S" --from neutral --to happy --where subject=s0002,s0003 --json --no-store
out_has '"subjects": 2' "two subjects kept"
expect 2 "--except a value no row has" "$ELSA" mean "$S" --except subject=s9
err_has "no row has subject = 's9'" "a misspelt held-out value is refused"
expect 2 "--except every row" "$ELSA" pca "$S" --except expression=neutral,happy,angry
err_has "no row meets expression!=neutral,happy,angry" "empty selection named"
expect 1 "--except without =" "$ELSA" mean "$S" --except subject
err_has "--except 'subject': need KEY=VALUE" "malformed --except named"
expect 1 "--except KEY!=VALUE" "$ELSA" expr "$S" --from neutral --to happy --except 'subject!=s0001'
expect 2 "expr --where of an unknown label" "$ELSA" expr "$S" --from neutral --to happy --where colour=red
err_has "no label 'colour'" "unknown key named"

# bad inputs shared by the store commands
expect 2 "unknown label key" "$ELSA" pca "$S" --where colour=red
err_has "no label 'colour'" "names the key"
expect 2 "unknown label value" "$ELSA" mean "$S" --where expression=sleepy
err_has "values: angry" "lists the values"
expect 2 "empty selection" "$ELSA" pca "$S" --where expression=happy --where subject=s0004
err_has "no row meets" "says the selection is empty"
expect 1 "malformed --where" "$ELSA" dist "$S" --where expression -o "$T/d.csv"
expect 1 "k > N - 1" "$ELSA" pca "$S" --modes 14
err_has "at most 13 modes" "gives the bound"
expect 2 "one row: no PCA" "$ELSA" pca "$S" --where subject=s0004 --where expression=angry
echo "not a store" > "$T/plain.h5"
expect 2 "mean on a non-store file" "$ELSA" mean "$T/plain.h5"
err_has "not an HDF5 file" "says it is not a store"
expect 2 "pca on a non-store file" "$ELSA" pca "$T/plain.h5"
expect 2 "dist on a non-store file" "$ELSA" dist "$T/plain.h5" -o "$T/o.csv"
expect 2 "walk on a non-store file" "$ELSA" walk "$T/plain.h5" --mode 1 -o "$T/w_%d.obj"
expect 2 "project on a non-store file" "$ELSA" project "$T/plain.h5"
expect 4 "missing store" "$ELSA" pca "$T/absent.h5"
expect 1 "no store" "$ELSA" pca
expect 1 "unknown option" "$ELSA" mean "$S" --frobnicate

if [ $fails -ne 0 ]; then echo "$fails FAILED"; exit 1; fi
echo "all passed"
