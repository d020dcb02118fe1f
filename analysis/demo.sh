#!/bin/sh
# elsa's main job, end to end on human faces composed from the ICT face model
# that ships with elsa (data/ict-face, MIT licence; no other data needed):
#   synth ict -> import -> mean -> PCA -> walks of modes 1-2 -> projections
#   -> expression transfer (also to a subject held out) -> Procrustes vs
#   edge lengths, with how well each finds the same subject or expression
#   -> neutral-to-happy interpolation; meshes, contact sheets, plots and
#   report.md in OUT.
# Usage: analysis/demo.sh [OUT]   (ELSA=path/to/elsa, default build/apps/elsa;
# SUBJECTS, default 12).  Every step is an ordinary elsa command: read this
# file to see how.  'elsa synth faces' makes the synthetic egg-shaped faces
# with known truth instead (the generator the tests use).
set -eu
OUT=${1:-out}
ELSA=${ELSA:-build/apps/elsa}
SUBJECTS=${SUBJECTS:-12}
mkdir -p "$OUT/meshes"
LOG="$OUT/demo.log"
: >"$LOG"
t0=$(date +%s)
step() { printf '%-58s' "$1" >&2; echo "== $1" >>"$LOG"; }
done_() { echo " ok ($(( $(date +%s) - t0 )) s)" >&2; }
run() { "$ELSA" "$@" >>"$LOG" 2>&1 || { echo " FAILED: elsa $*" >&2; tail -n 5 "$LOG" >&2; exit 1; }; }
M="$OUT/meshes"
S="$OUT/faces.h5"

step "1. ICT faces: $SUBJECTS subjects x neutral/happy/angry"
rm -rf "$OUT/faces"
run synth ict --subjects "$SUBJECTS" --identities 30 -q -o "$OUT/faces"
done_

step "2. import into one store"
rm -f "$S"
run import -q -o "$S" --labels "$OUT/faces/labels.csv" "$OUT/faces"
"$ELSA" info "$S" >"$OUT/info.txt"
done_

step "3. mean neutral face"
run mean "$S" --where expression=neutral -o "$M/mean_neutral.obj" --progress
done_

step "4. PCA (10 modes)"
run pca "$S" --modes 10 --json
"$ELSA" pca "$S" --modes 10 --no-store >"$OUT/pca.txt"
done_

step "5. walks along modes 1 and 2 (-2, 0, +2 sd)"
for i in 1 2; do
    run walk "$S" --mode $i --sigmas -2:2:3 --clamp -o "$M/walk${i}_%d.obj" --report "$OUT/walk$i.csv" \
        --report-faces "$OUT/walk${i}_faces_%d.csv" --progress
done
done_

step "6. projections: scores, compactness, generalisation"
run project "$S" --modes 3 -o "$OUT/scores.csv" --quality --quality-output "$OUT/quality.csv"
done_

step "7. expressions: mean changes, and one held out"
run expr "$S" --from neutral --to happy -o "$M/mean_happy.obj" --progress
run expr "$S" --from neutral --to angry -o "$M/mean_angry.obj" --progress
# s0003's smile learnt from the other subjects only, given to s0003's neutral face
run expr "$S" --from neutral --to happy --except subject=s0003 --subject s0003 --clamp \
    -o "$M/s0003_happy_learnt.obj" --no-store --progress
run export "$S" --row s0003_neutral -o "$M/s0003_neutral.obj"
run export "$S" --row s0003_happy -o "$M/s0003_happy.obj"
done_

step "8. Procrustes vs edge lengths; same subject, same expression"
run compare "$S" --by subject --by expression --by-output "$OUT/retrieval.csv" \
    --edge-output "$OUT/edge_dist.csv" --procrustes-output "$OUT/procrustes_dist.csv" --progress
"$ELSA" compare "$S" --by subject --by expression >"$OUT/compare.txt"
"$ELSA" compare "$S" --by subject --by expression --json >"$OUT/compare.json"
done_

step "9. neutral -> happy interpolation (5 frames)"
mkdir -p "$OUT/interp"
run interp "$OUT/faces/s0001_neutral.ply" "$OUT/faces/s0001_happy.ply" --frames 5 \
    -o "$OUT/interp/frame_%02d.obj" --report "$OUT/interp.csv" --progress
done_

step "10. pictures and plots"
F="$OUT/figures"
mkdir -p "$F"
run render "$M/mean_neutral.obj" "$M/mean_happy.obj" "$M/mean_angry.obj" "$M/s0003_neutral.obj" \
    "$M/s0003_happy.obj" "$M/s0003_happy_learnt.obj" --grid 3x2 \
    --captions "mean neutral,mean + happy change,mean + angry change,s0003 neutral,s0003 happy (its own),s0003 + happy learnt without s0003" \
    -o "$F/expressions.png"
run render "$M"/walk1_*.obj "$M"/walk2_*.obj --grid 3x2 \
    --captions "mode 1 -2 sd,mode 1 mean,mode 1 +2 sd,mode 2 -2 sd,mode 2 mean,mode 2 +2 sd" \
    -o "$F/walks.png"
# where the mode-1 +2 sd face misses its target lengths, and where it bends outside the
# range of the faces it was learnt from (per-face values of walk --report-faces)
run render "$M/walk1_2.obj" --scalar "$OUT/walk1_faces_2.csv" --column length_error --colorbar \
    --captions "mode 1 +2 sd: relative edge-length error per face" -o "$F/walk_length_error.png"
run render "$M/walk1_2.obj" --scalar "$OUT/walk1_faces_2.csv" --column outside --colorbar \
    --captions "mode 1 +2 sd: share of edges bent outside the range" \
    -o "$F/walk_outside.png"
run render "$OUT"/interp/frame_*.obj --grid 5x1 -o "$F/interp.png" \
    --captions "neutral,1/4,1/2,3/4,happy"
run plot scatter "$OUT/scores.csv" --x s1 --y s2 --color-by expression \
    --title "PCA scores by expression" -o "$F/scores.png"
run plot lines "$OUT/quality.csv" --x k --y compactness --title "compactness" -o "$F/compactness.png"
run plot heatmap "$OUT/edge_dist.csv" --by subject --labels "$S" \
    --title "edge-length distances (scale-normalised), by subject" -o "$F/edge_dist.png"
run plot heatmap "$OUT/procrustes_dist.csv" --by subject --labels "$S" \
    --title "full Procrustes distances, by subject" -o "$F/procrustes_dist.png"
run plot bars "$OUT/retrieval.csv" --x name --y nn_same,map,chance \
    --title "same subject / same expression: nearest neighbour, mean average precision" \
    -o "$F/retrieval.png"
run plot lines "$OUT/interp.csv" --x frame --y max_rel,rms_rel --logy \
    --title "neutral to happy: edge-length errors per frame" -o "$F/interp_errors.png"
done_

step "11. report"
{
    echo "# elsa demo report"
    echo
    echo "Human faces composed from the ICT face model that ships with elsa (\`data/ict-face\`, MIT"
    echo "licence): $SUBJECTS subjects, each neutral + a random mix of the 30 identity modes, with happy and"
    echo "angry expressions from the model's smile, squint, brow, sneer and frown shapes (11,248"
    echo "vertices). All made, analysed and drawn by the commands in \`analysis/demo.sh\`; the full log is"
    echo "\`demo.log\`."
    echo
    echo '## The store'
    echo '```'; cat "$OUT/info.txt"; echo '```'
    echo
    echo '## Expressions: the mean change added to the mean neutral face, and to a subject held out'
    echo 'The last panel gives s0003 the smile learnt from the other subjects only (`expr --except'
    echo 'subject=s0003 --subject s0003`); the fifth is its own.'
    echo
    echo '![expressions](figures/expressions.png)'
    echo
    echo '## Walks along the first two modes'
    echo '![walks](figures/walks.png)'
    echo
    echo 'Where the +2 sd face of mode 1 is not quite a face of these lengths: the relative'
    echo 'edge-length error of each face, and the share of its edges bent outside the range of the'
    echo 'faces the model was learnt from (`walk --report-faces`, drawn by `render --scalar --column`):'
    echo
    echo '![length error](figures/walk_length_error.png) ![outside](figures/walk_outside.png)'
    echo '```'; head -n 14 "$OUT/pca.txt"; echo '```'
    echo
    echo '## Where the faces sit: scores on modes 1 and 2'
    echo '![scores](figures/scores.png)'
    echo
    echo '![compactness](figures/compactness.png)'
    echo
    echo '## Edge-length vs Procrustes distances: who finds the same subject, the same expression'
    echo 'Leave-one-out retrieval (`compare --by subject --by expression`): the share of faces whose'
    echo 'nearest other face has the same label, the mean average precision, and the ratio of mean'
    echo 'distances between and within labels, for each distance; chance is what a distance blind'
    echo 'to the label scores.'
    echo
    echo '![retrieval](figures/retrieval.png)'
    echo '```'; cat "$OUT/compare.txt"; echo '```'
    echo
    echo '![edge-length distances](figures/edge_dist.png)'
    echo
    echo '![Procrustes distances](figures/procrustes_dist.png)'
    echo
    echo '## Neutral to happy by edge-length interpolation'
    echo '![interpolation](figures/interp.png)'
    echo
    echo '![errors](figures/interp_errors.png)'
} >"$OUT/report.md"
done_
echo "elsa demo: done in $(( $(date +%s) - t0 )) s; open $OUT/report.md (figures in $OUT/figures)" >&2
