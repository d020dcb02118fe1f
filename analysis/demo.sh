#!/bin/sh
# elsa's main job, end to end on synthetic faces (no data needed):
#   synth faces -> import -> mean -> PCA -> walks of modes 1-3 -> projections
#   -> expression synthesis -> Procrustes vs edge lengths -> neutral-to-happy
#   interpolation; meshes, contact sheets, plots and report.md in OUT.
# Usage: analysis/demo.sh [OUT]   (ELSA=path/to/elsa, default build/apps/elsa)
# Every step is an ordinary elsa command: read this file to see how.
set -eu
OUT=${1:-out}
ELSA=${ELSA:-build/apps/elsa}
SUBJECTS=${SUBJECTS:-12}
VERTICES=${VERTICES:-3000}
mkdir -p "$OUT/meshes"
LOG="$OUT/demo.log"
: >"$LOG"
t0=$(date +%s)
step() { printf '%-58s' "$1" >&2; echo "== $1" >>"$LOG"; }
done_() { echo " ok ($(( $(date +%s) - t0 )) s)" >&2; }
run() { "$ELSA" "$@" >>"$LOG" 2>&1 || { echo " FAILED: elsa $*" >&2; tail -n 5 "$LOG" >&2; exit 1; }; }
M="$OUT/meshes"

step "1. synthetic faces: $SUBJECTS subjects x neutral/happy/angry"
rm -rf "$OUT/faces"
run synth faces --subjects "$SUBJECTS" --vertices "$VERTICES" -q -o "$OUT/faces"
done_

step "2. import into one store"
rm -f "$OUT/faces.h5"
run import -q -o "$OUT/faces.h5" --labels "$OUT/faces/labels.csv" "$OUT/faces"
"$ELSA" info "$OUT/faces.h5" >"$OUT/info.txt"
done_

step "3. mean neutral face"
run mean "$OUT/faces.h5" --where expression=neutral -o "$M/mean_neutral.obj"
done_

step "4. PCA (10 modes)"
run pca "$OUT/faces.h5" --modes 10 --json
"$ELSA" pca "$OUT/faces.h5" --modes 10 --no-store >"$OUT/pca.txt"
done_

step "5. walks along modes 1-3 (-2..2 sd)"
for i in 1 2 3; do
    run walk "$OUT/faces.h5" --mode $i --sigmas -2:2:5 -o "$M/walk${i}_%d.obj" --report "$OUT/walk$i.csv"
done
done_

step "6. projections: scores, compactness, generalisation"
run project "$OUT/faces.h5" --modes 3 -o "$OUT/scores.csv" --quality --quality-output "$OUT/quality.csv"
done_

step "7. expressions: mean happy and angry changes"
run expr "$OUT/faces.h5" --from neutral --to happy -o "$M/mean_happy.obj"
run expr "$OUT/faces.h5" --from neutral --to angry -o "$M/mean_angry.obj"
run expr "$OUT/faces.h5" --from neutral --to happy --subject s0003 -o "$M/s0003_happy.obj"
run export "$OUT/faces.h5" --row s0003_neutral -o "$M/s0003_neutral.obj"
done_

step "8. Procrustes vs edge-length distances"
run procrustes "$OUT/faces.h5" -o "$OUT/procrustes.csv"
run compare "$OUT/faces.h5" --edge-output "$OUT/edge_dist.csv" --procrustes-output "$OUT/procrustes_dist.csv"
"$ELSA" compare "$OUT/faces.h5" --json >"$OUT/compare.json"
done_

step "9. neutral -> happy interpolation (8 frames)"
mkdir -p "$OUT/interp"
run interp "$OUT/faces/s0001_neutral.ply" "$OUT/faces/s0001_happy.ply" --frames 8 \
    -o "$OUT/interp/frame_%02d.obj" --report "$OUT/interp.csv"
done_

step "10. pictures and plots"
F="$OUT/figures"
mkdir -p "$F"
run render "$M/mean_neutral.obj" "$M/mean_happy.obj" "$M/mean_angry.obj" "$M/s0003_neutral.obj" \
    "$M/s0003_happy.obj" --grid 5x1 --view front \
    --captions "mean neutral,mean + happy,mean + angry,s0003,s0003 + happy" -o "$F/expressions.png"
run render "$M"/walk1_*.obj "$M"/walk2_*.obj "$M"/walk3_*.obj --grid 5x3 --view front \
    --captions "mode 1 -2sd,-1sd,mean,+1sd,+2sd,mode 2 -2sd,-1sd,mean,+1sd,+2sd,mode 3 -2sd,-1sd,mean,+1sd,+2sd" \
    -o "$F/walks.png"
run render "$OUT"/interp/frame_*.obj --grid 8x1 --view front -o "$F/interp.png" \
    --captions "0,1,2,3,4,5,6,7"
run plot scatter "$OUT/scores.csv" --x s1 --y s2 --color-by expression \
    --title "PCA scores by expression" -o "$F/scores.png"
run plot lines "$OUT/quality.csv" --x k --y compactness --title "compactness" -o "$F/compactness.png"
run plot heatmap "$OUT/edge_dist.csv" --title "edge-length distances (scale-normalised)" -o "$F/edge_dist.png"
run plot lines "$OUT/interp.csv" --x frame --y max_rel,rms_rel --logy \
    --title "neutral to happy: edge-length errors per frame" -o "$F/interp_errors.png"
done_

step "11. report"
{
    echo "# elsa demo report"
    echo
    echo "Synthetic faces ($SUBJECTS subjects, neutral/happy/angry, about $VERTICES vertices), all made,"
    echo "analysed and drawn by the commands in \`analysis/demo.sh\`; the full log is \`demo.log\`."
    echo
    echo '## The store'
    echo '```'; cat "$OUT/info.txt"; echo '```'
    echo
    echo '## Expressions: the mean change added to the mean neutral face and to one subject'
    echo '![expressions](figures/expressions.png)'
    echo
    echo '## Walks along the first three modes'
    echo '![walks](figures/walks.png)'
    echo '```'; head -n 20 "$OUT/pca.txt"; echo '```'
    echo
    echo '## Where the faces sit: scores on modes 1 and 2'
    echo '![scores](figures/scores.png)'
    echo
    echo '![compactness](figures/compactness.png)'
    echo
    echo '## Edge-length vs Procrustes distances'
    echo '![distances](figures/edge_dist.png)'
    echo '```'; cat "$OUT/compare.json"; echo '```'
    echo
    echo '## Neutral to happy by edge-length interpolation'
    echo '![interpolation](figures/interp.png)'
    echo
    echo '![errors](figures/interp_errors.png)'
} >"$OUT/report.md"
done_
echo "elsa demo: done in $(( $(date +%s) - t0 )) s; open $OUT/report.md (figures in $OUT/figures)" >&2
