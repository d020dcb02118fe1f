#!/bin/sh
# Hostile inputs on the command line: every run here hands elsa something a
# careless or hostile user could give it, and must end in a clean refusal
# (the expected exit status, one "elsa <cmd>: ..." line), never a crash, and
# never with a file the command read changed.  Closes with the figures
# "N bad inputs tried, N refused cleanly, N crashes, N inputs overwritten".
# Usage: test_hostile.sh PATH/TO/elsa PATH/TO/hostile_store
set -u
ELSA=$1
MAKE=${2:-}
CLI_NAME=hostile
CLI_ONE_LINE=1
. "$(dirname "$0")/../common/cli.sh"
tried=0 refused=0 crashes=0 overwritten=0

# Every file under $T/in is an input that no command may change: their sums
# are taken before each hostile run and compared after it.
IN=$T/in
mkdir -p "$IN"
guard_sum() { find "$IN" -type f ! -name '.*' -print0 | sort -z | xargs -0 md5sum 2>/dev/null; }
# hostile CODE DESCRIPTION command...: a bad input, refused with CODE
hostile() {
    want=$1
    before=$(guard_sum)
    f0=$fails
    expect "$@"
    got=$?
    tried=$((tried + 1))
    st=$(cat "$T/status" 2>/dev/null || echo 0)
    if [ "$st" -ge 128 ] || grep -q -E "Sanitizer|runtime error|Segmentation|Aborted" "$T/err"; then
        crashes=$((crashes + 1)); bad "$2: crashed (exit $st)"
    elif [ "$fails" -eq "$f0" ]; then
        refused=$((refused + 1))
    fi
    if [ "$(guard_sum)" != "$before" ]; then
        overwritten=$((overwritten + 1)); bad "$2: an input changed"
        guard_sum >"$T/now.md5"; echo "$before" | diff - "$T/now.md5" | head -5
    fi
}
# expect records the status for hostile's crash check
expect() {
    want=$1; what=$2; shift 2
    "$@" >"$T/out" 2>"$T/err"
    got=$?
    echo "$got" >"$T/status"
    if [ "$got" -ne "$want" ]; then
        bad "$what: exit $got, wanted $want"; head -c 2000 "$T/out" "$T/err"; return
    fi
    ok "$what (exit $got)"
    if [ "$want" -ne 0 ]; then
        lines=$(wc -l <"$T/err")
        max=1; [ "$want" -eq 1 ] && max=2
        if [ "$lines" -lt 1 ] || [ "$lines" -gt "$max" ] ||
            ! head -n 1 "$T/err" | grep -q '^elsa [a-z-]*: '; then
            bad "$what: message is not one 'elsa <cmd>: ...' line:"; head -c 2000 "$T/err"
        else echo "   $(head -n 1 "$T/err")"; fi
    fi
}

# --- fixtures ---------------------------------------------------------------
"$ELSA" synth bend --vertices 200 --steps 4 --format ply -q -o "$IN/b" || bad "synth bend"
"$ELSA" import -q -o "$IN/s.h5" "$IN/b" || bad "import"
"$ELSA" pca -q "$IN/s.h5" || bad "pca"
cp "$IN/b/bend000.ply" "$IN/a.ply"

# --- inputs destroyed -------------------------------------------------------
# %d in the folder part of a pattern: each frame's name is checked
mkdir -p "$IN/o/0" "$IN/o/1"
cp "$IN/b/bend000.ply" "$IN/o/0/a.ply"
cp "$IN/b/bend001.ply" "$IN/o/1/a.ply"
hostile 1 "interp: %d in the folder names the inputs" \
    "$ELSA" interp "$IN/o/0/a.ply" "$IN/o/1/a.ply" --frames 2 -o "$IN/o/%d/a.ply" -q
err_has "frame 0" "the frame is named"
# ... also through a link to the folder
ln -s "$IN/o" "$T/olink"
hostile 1 "interp: pattern through a folder link" \
    "$ELSA" interp "$IN/o/0/a.ply" "$IN/o/1/a.ply" --frames 2 -o "$T/olink/%d/a.ply" -q
# a frame whose folder is missing: refused before any frame is written
hostile 4 "interp: a frame's folder is missing" \
    "$ELSA" interp "$IN/o/0/a.ply" "$IN/o/1/a.ply" --frames 3 -o "$T/f%d/a.ply" -q
[ ! -e "$T/f0/a.ply" ] && ok "no frame written" || bad "a frame was written"
# -o DIR: the frames DIR/out_NNNN.obj
mkdir -p "$T/dir"
cp "$IN/b/bend000.ply" "$IN/out_0000.obj" 2>/dev/null
"$ELSA" export -q "$IN/s.h5" --row 0 -o "$IN/out_0000.obj" || bad "export"
hostile 1 "interp: -o DIR whose frame is an input" \
    "$ELSA" interp "$IN/out_0000.obj" "$IN/b/bend001.ply" --frames 2 -o "$IN" -q
# import --force: the labels CSV and the list are inputs
printf 'name,k\nbend000,x\n' >"$IN/lab.csv"
hostile 1 "import -f -o the labels CSV" \
    "$ELSA" import -q -f -o "$IN/lab.csv" --labels "$IN/lab.csv" "$IN/b/bend000.ply" "$IN/b/bend001.ply"
printf 'b/bend000.ply\nb/bend001.ply\n' >"$IN/list.txt"
hostile 1 "import -f -o the list" "$ELSA" import -q -f -o "$IN/list.txt" --list "$IN/list.txt"
# walk --report against a frame
mkdir -p "$T/wr"
"$ELSA" walk -q "$IN/s.h5" --mode 1 --sigmas -1:1:2 -o "$T/wr/w_%d.obj" || bad "walk"
cp "$T/wr/w_1.obj" "$IN/w_1.obj"
hostile 1 "walk --report is a frame" \
    "$ELSA" walk "$IN/s.h5" --mode 1 --sigmas -1:1:2 -o "$T/wr/w_%d.obj" --report "$T/wr/w_1.obj"
err_has "frame 1" "the frame is named"
# embed with more than 64 meshes: the last one is checked too
set --
for i in $(seq 1 66); do set -- "$@" "$IN/b/bend000.ply"; done
hostile 1 "embed: the 66th input is the output" "$ELSA" embed -q "$@" "$IN/a.ply" -o "$IN/a.ply"
# render: a scalar file is the picture
printf '1\n2\n' >"$IN/v.png"
hostile 1 "render -o the scalar file" \
    "$ELSA" render "$IN/a.ply" --scalar "$IN/v.png" -o "$IN/v.png"
# plot: the script is the CSV
printf 'a,b\n1,2\n3,4\n' >"$IN/t.csv"
hostile 1 "plot --script the CSV" \
    "$ELSA" plot scatter "$IN/t.csv" -o "$T/t.png" --script "$IN/t.csv" --x a --y b
# synth --force over the folder that holds the ICT model
mkdir -p "$IN/model"
echo keep >"$IN/model/keep.txt"
hostile 1 "synth --force over the model folder" \
    "$ELSA" synth ict --model "$IN/model" --force -o "$IN"
# conformal: its frame pattern is checked frame by frame too
mkdir -p "$IN/c/0"
"$ELSA" synth icosahedron --format obj -q -o "$IN/ico" || bad "synth icosahedron"
cp "$IN/ico/regular.obj" "$IN/c/0/m.obj"
hostile 1 "conformal: a frame is the input" \
    "$ELSA" conformal -q "$IN/c/0/m.obj" --steps 2 -o "$IN/c/%d/m.obj"
# output patterns: only %d and %0Nd (N <= 9)
hostile 1 "pattern %2147483648d" \
    "$ELSA" walk "$IN/s.h5" --mode 1 --sigmas -1:1:2 -o "$T/w_%2147483648d.obj"
hostile 1 "pattern %-5d" "$ELSA" walk "$IN/s.h5" --mode 1 --sigmas -1:1:2 -o "$T/w_%-5d.obj"
hostile 1 "pattern %010d" "$ELSA" walk "$IN/s.h5" --mode 1 --sigmas -1:1:2 -o "$T/w_%010d.obj"
expect 0 "pattern %09d is fine" "$ELSA" walk -q "$IN/s.h5" --mode 1 --sigmas -1:1:2 -o "$T/w_%09d.obj"
exists "$T/w_000000001.obj" "%09d frame written"

# --- hostile stores (made by hostile_store through HDF5: checksums right) --
if [ -n "$MAKE" ] && [ -x "$MAKE" ]; then
    S=$IN/s.h5
    H=$IN/h
    mkdir -p "$H"
    mk() { out=$1; shift; "$MAKE" "$S" "$H/$out" "$@" || bad "hostile_store $*"; }
    mk rows12.h5 rows 1000000000000
    mk rows7.h5 rows 10000000
    for c in info "export --row 3 -o $T/x.obj" "mean --no-store" "dist -o $T/d.csv"; do
        hostile 2 "1e12 claimed rows: $c" timeout 20 "$ELSA" $c "$H/rows12.h5"
        err_has "/shapes/" "the dataset is named"
    done
    hostile 2 "1e12 claimed rows: interp S:4 S:0" timeout 20 \
        "$ELSA" interp "$H/rows12.h5:#4" "$H/rows12.h5:#0" --frames 2 -o "$T/i_%d.obj" -q
    hostile 2 "1e7 claimed rows: info" timeout 20 "$ELSA" info "$H/rows7.h5"
    mk big.h5 length 0 3 1e300
    hostile 2 "a length of 1e300: dist" "$ELSA" dist -o "$T/d.csv" "$H/big.h5"
    err_has "1e+300" "the length is named"
    hostile 2 "a length of 1e300: pca" "$ELSA" pca --no-store "$H/big.h5"
    mk neg.h5 length 1 2 -0.01
    hostile 2 "a length of -0.01: export --lengths" "$ELSA" export "$H/neg.h5" --lengths --row 1
    mk zero.h5 length 2 0 0
    hostile 2 "a length of 0: mean" "$ELSA" mean --no-store "$H/zero.h5"
    NM=$("$ELSA" export "$S" --row 0 -o - --lengths >/dev/null 2>&1; "$ELSA" info "$S" | sed -n 's/  rows: \([^ ,]*\).*/\1/p')
    HEX=$(printf '%s' "$NM" | od -An -tx1 | tr -d ' \n')
    # expr reads its rows through the same check
    "$ELSA" synth faces --vertices 200 --subjects 3 --format ply -q -o "$IN/f" || bad "synth faces"
    "$ELSA" import -q -o "$IN/f.h5" --labels "$IN/f/labels.csv" "$IN/f" || bad "import faces"
    "$MAKE" "$IN/f.h5" "$H/fneg.h5" length 1 2 -0.01 || bad "hostile_store faces"
    hostile 2 "a length of -0.01: expr" "$ELSA" expr --no-store "$H/fneg.h5" --from neutral --to happy
    err_has "has length -0.01" "the length is named"
    "$MAKE" "$IN/f.h5" "$H/fzero.h5" length 2 2 0 || bad "hostile_store faces"
    hostile 2 "a length of 0: expr" "$ELSA" expr --no-store "$H/fzero.h5" --from neutral --to happy
    mk dup.h5 name 1 "$HEX"
    hostile 2 "duplicate row names: info" "$ELSA" info "$H/dup.h5"
    err_has "both named" "the rows are named"
    hostile 2 "duplicate row names: export --row" "$ELSA" export "$H/dup.h5" --row "$NM" -o "$T/d.obj"
    mk utf.h5 name 0 fffe
    hostile 2 "a non-UTF-8 name: info" "$ELSA" info "$H/utf.h5"
    hostile 2 "a non-UTF-8 name: dist" "$ELSA" dist -o "$T/d.csv" "$H/utf.h5"
    mk nl.h5 name 0 610a62
    hostile 2 "a newline in a name: info" "$ELSA" info "$H/nl.h5"
    mk lab.h5 label subject 0 c328
    hostile 2 "a non-UTF-8 label: info" "$ELSA" info "$H/lab.h5"
    mk labnl.h5 label note 0 610a62
    expect 0 "a newline in a label: info" "$ELSA" info "$H/labnl.h5"
    out_has 'a\\nb 1' "shown escaped on one line"
    mk nanpos.h5 position 0 4 nan
    hostile 2 "a NaN position: export --row" "$ELSA" export "$H/nanpos.h5" --row 0 -o "$T/n.obj"
    hostile 2 "a NaN position: procrustes" "$ELSA" procrustes "$H/nanpos.h5"
    mk infbend.h5 bending 0 5 inf
    hostile 2 "an inf bending angle: mean" "$ELSA" mean --no-store "$H/infbend.h5"
    mk res.h5 results-dataset
    hostile 2 "/results is a dataset: info" "$ELSA" info "$H/res.h5"
    hostile 2 "/results is a dataset: pca" "$ELSA" pca "$H/res.h5"
    mk cnames.h5 corrupt /shapes/names
    hostile 2 "a corrupt names chunk: export --row" "$ELSA" export "$H/cnames.h5" --row 2 -o "$T/c.obj"
    [ ! -e "$T/c.obj" ] && ok "nothing written" || bad "export wrote $T/c.obj"
    mk clen.h5 corrupt /shapes/lengths
    expect 0 "a corrupt lengths chunk: info (reads no rows)" "$ELSA" info "$H/clen.h5"
    hostile 2 "a corrupt lengths chunk: info --verify" "$ELSA" info --verify "$H/clen.h5"
    err_has "/shapes/lengths" "the dataset is named"
    expect 0 "info --verify of a good store" "$ELSA" info --verify "$S"
    out_has "verified" "says it verified"
else
    echo "SKIP: hostile stores (no hostile_store program)"
fi

# --- stale temporaries of killed writers ------------------------------------
cp "$IN/s.h5" "$T/st.h5"
sh -c 'exit 0' & dead=$!; wait $dead
printf 'junk' >"$T/.st.h5.elsa-tmp.$dead.abc"
touch -d '2 hours ago' "$T/.st.h5.elsa-tmp.$dead.abc"
expect 0 "info mentions a stale temporary" "$ELSA" info "$T/st.h5"
out_has "temporary file of killed elsa processes" "info says so"
expect 0 "pca removes it" "$ELSA" pca -q "$T/st.h5"
err_has "removed 1 temporary file" "pca says so"
[ ! -e "$T/.st.h5.elsa-tmp.$dead.abc" ] && ok "stale temporary removed" || bad "stale temporary kept"
# a live writer's temporary (its pid alive, its lock held) is kept
sleep 30 & live=$!
printf 'live' >"$T/.st.h5.elsa-tmp.$live.def"
expect 0 "pca keeps a live writer's file" "$ELSA" pca -q "$T/st.h5"
[ -e "$T/.st.h5.elsa-tmp.$live.def" ] && ok "live temporary kept" || bad "live temporary removed"
kill $live 2>/dev/null

# --- text and mesh inputs -----------------------------------------------------
printf 'OFF 3 1 0\n-1 0 0\n1 0 0\n0 1 0\n3 0 1 2\n' >"$IN/neg.off"
hostile 2 "OFF counts on the OFF line, a negative first coordinate" "$ELSA" info "$IN/neg.off"
err_has "line 1" "the line is named"
python3 -c "import sys; sys.stdout.write('name,' + ','.join('k%d' % i for i in range(1000000)) + '\n')" >"$IN/wide.csv"
hostile 2 "a labels CSV with 10^6 columns" timeout 20 \
    "$ELSA" import -q -o "$T/w.h5" --labels "$IN/wide.csv" "$IN/b"
"$ELSA" export -q "$S" --lengths --row 0 -o "$IN/len.txt" || bad "export lengths"
{ cat "$IN/len.txt"; printf '\0\0junk\n'; } >"$IN/nul.txt"
hostile 2 "a lengths file with NUL bytes" "$ELSA" embed "$IN/b/bend000.ply" --lengths "$IN/nul.txt" -o "$T/e.obj"
err_has "NUL" "the NUL byte is named"
awk '{ printf "%.17g\n", $1 * 1e200 }' "$IN/len.txt" >"$IN/len200.txt"
hostile 2 "lengths scaled by 1e200" "$ELSA" embed "$IN/b/bend000.ply" --lengths "$IN/len200.txt" -o "$T/e.obj"
err_has "outside the lengths elsa takes" "the range is stated"
awk '{ printf "%.17g\n", $1 * 1e20 }' "$IN/len.txt" >"$IN/len20.txt"
expect 0 "lengths scaled by 1e20 embed" "$ELSA" embed -q "$IN/b/bend000.ply" --lengths "$IN/len20.txt" -o "$T/e20.obj"
exists "$T/e20.obj" "the 1e20 mesh is written"
cp "$IN/b/bend000.ply" "$(printf "$IN/\377\376.ply")"
hostile 2 "a mesh file name that is not UTF-8" "$ELSA" import -q -o "$T/u.h5" "$(printf "$IN/\377\376.ply")" "$IN/b/bend001.ply"
err_has 'xff' "the name is shown escaped"
"$ELSA" import -q -o "$T/np.h5" "$IN/b" || bad "import np"
hostile 2 "a failing walk without a stored PCA says one line" \
    "$ELSA" walk "$T/np.h5" --mode 1 --sigmas 80:80:1 -o "$T/w.obj"

# --- concurrent appends: the lock cannot be raced -----------------------------
# 30 trials, 3 writers started together on one 4-row store, each adding its
# own 4 rows: each writer either commits or is refused with the lock message,
# and the store ends with exactly the rows of those that committed.
mkdir -p "$T/race"
for w in 1 2 3; do
    mkdir -p "$T/race/m$w"
    for f in "$IN"/b/*.ply; do cp "$f" "$T/race/m$w/w${w}_$(basename "$f")"; done
done
race_bad=0 race_both=0
for trial in $(seq 1 30); do
    cp "$IN/s.h5" "$T/race/r.h5"
    for w in 1 2 3; do
        "$ELSA" import -q --append -o "$T/race/r.h5" "$T/race/m$w" >"$T/race/o$w" 2>"$T/race/e$w" &
    done
    wait
    won=0
    for w in 1 2 3; do
        if [ -s "$T/race/e$w" ]; then
            grep -q "another elsa process is updating" "$T/race/e$w" || { race_bad=$((race_bad + 1)); cat "$T/race/e$w"; }
        else won=$((won + 1)); fi
    done
    [ "$won" -gt 1 ] && race_both=$((race_both + 1))
    n=$("$ELSA" info --json "$T/race/r.h5" | python3 -c 'import json,sys; print(json.load(sys.stdin)["stores"][0]["N"])')
    [ "$n" -eq $((4 + 4 * won)) ] || { race_bad=$((race_bad + 1)); echo "trial $trial: $won committed, N $n"; }
done
[ "$race_bad" -eq 0 ] && ok "30 races of 3 appends: every store has the rows of its committed writers ($race_both trials with more than one commit, one after the other)" || bad "appends raced: $race_bad bad outcomes"

echo "hostile: $tried bad inputs tried, $refused refused cleanly, $crashes crashes, $overwritten inputs overwritten"
[ "$fails" -eq 0 ] || { echo "$fails failed"; exit 1; }
