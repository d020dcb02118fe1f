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
# output patterns: only %d and %0Nd (N <= 9)
hostile 1 "pattern %2147483648d" \
    "$ELSA" walk "$IN/s.h5" --mode 1 --sigmas -1:1:2 -o "$T/w_%2147483648d.obj"
hostile 1 "pattern %-5d" "$ELSA" walk "$IN/s.h5" --mode 1 --sigmas -1:1:2 -o "$T/w_%-5d.obj"
hostile 1 "pattern %010d" "$ELSA" walk "$IN/s.h5" --mode 1 --sigmas -1:1:2 -o "$T/w_%010d.obj"
expect 0 "pattern %09d is fine" "$ELSA" walk -q "$IN/s.h5" --mode 1 --sigmas -1:1:2 -o "$T/w_%09d.obj"
exists "$T/w_000000001.obj" "%09d frame written"

echo "hostile: $tried bad inputs tried, $refused refused cleanly, $crashes crashes, $overwritten inputs overwritten"
[ "$fails" -eq 0 ] || { echo "$fails failed"; exit 1; }
