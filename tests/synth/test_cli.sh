#!/bin/sh
# The `elsa synth` command line: files written, help, and every error path
# with its exit status.  Usage: test_cli.sh PATH/TO/elsa
set -u
ELSA=$1
CLI_NAME=synth-cli
CLI_ONE_LINE=1
. "$(dirname "$0")/../common/cli.sh"

# faces --subjects 3: 9 meshes + labels.csv, names = files, header row
expect 0 "faces --subjects 3" "$ELSA" synth faces --subjects 3 --vertices 2000 -q -o "$T/faces"
n=$(ls "$T/faces" | grep -c '\.ply$')
[ "$n" -eq 9 ] && ok "9 ply files" || bad "expected 9 ply files, found $n"
[ -f "$T/faces/labels.csv" ] && ok "labels.csv" || bad "no labels.csv"
head -n 1 "$T/faces/labels.csv" | grep -q '^name,subject,expression,intensity,width,nose,chin,cheeks,brow$' \
    && ok "labels header" || bad "labels header: $(head -n 1 "$T/faces/labels.csv")"
rows=$(tail -n +2 "$T/faces/labels.csv" | wc -l)
[ "$rows" -eq 9 ] && ok "9 label rows" || bad "expected 9 label rows, found $rows"
missing=0
for name in $(tail -n +2 "$T/faces/labels.csv" | cut -d, -f1); do
    [ -f "$T/faces/$name.ply" ] || missing=$((missing + 1))
done
[ "$missing" -eq 0 ] && ok "every label row names a file" || bad "$missing rows without a file"
grep -q '^s0002_angry,s0002,angry,' "$T/faces/labels.csv" && ok "row s0002_angry" || bad "no row s0002_angry"
ls "$T" | grep -q 'tmp-' && bad "temporary folder left behind" || ok "no temporary folder left"
# the files share one connectivity (elsa info)
expect 0 "elsa info on the set" "$ELSA" info -q "$T/faces"/*.ply
grep -q "all 9 files share one connectivity" "$T/out" && ok "one connectivity" || bad "connectivity: $(tail -n 1 "$T/out")"
# determinism: the same seed gives the same bytes, another seed other bytes
expect 0 "faces again" "$ELSA" synth faces --subjects 3 --vertices 2000 -q -o "$T/faces2"
cmp -s "$T/faces/s0001_happy.ply" "$T/faces2/s0001_happy.ply" && ok "same seed, same bytes" || bad "same seed differs"
expect 0 "faces seed 7" "$ELSA" synth faces --subjects 3 --vertices 2000 --seed 7 -q -o "$T/faces3"
cmp -s "$T/faces/s0001_happy.ply" "$T/faces3/s0001_happy.ply" && bad "other seed, same bytes" || ok "other seed, other bytes"
# formats
expect 0 "icosahedron --format obj" "$ELSA" synth icosahedron --format obj -q -o "$T/ico/"
[ -f "$T/ico/regular.obj" ] && [ -f "$T/ico/pushed.obj" ] && ok "two obj files" || bad "icosahedron files"
expect 0 "barbell --format off" "$ELSA" synth barbell --vertices 500 --format off -q -o "$T/bb"
[ "$(ls "$T/bb" | grep -c '\.off$')" -eq 4 ] && ok "four off files" || bad "barbell files"
for k in arm bend torus-barrel; do
    expect 0 "$k" "$ELSA" synth $k --vertices 600 -o "$T/$k"
    expect 0 "elsa info $k" "$ELSA" info -q "$T/$k"/*.ply
done
expect 0 "bend --open --steps 4" "$ELSA" synth bend --open --steps 4 --vertices 600 -q -o "$T/bendo"
grep -q "boundary loops 1" "$T/out" 2>/dev/null
"$ELSA" info "$T/bendo/bend003.ply" | grep -q "boundary loops 1" && ok "open bend has a boundary" || bad "open bend boundary"
# an existing empty folder is fine
mkdir "$T/empty"
expect 0 "existing empty folder" "$ELSA" synth icosahedron -q -o "$T/empty"

# help
expect 0 "synth --help" "$ELSA" synth --help
grep -q "torus-barrel" "$T/out" && ok "help lists the kinds" || bad "help text"
expect 0 "elsa help synth" "$ELSA" help synth
for k in faces ict barbell arm bend torus-barrel icosahedron; do
    expect 0 "synth $k --help" "$ELSA" synth $k --help
    grep -q "usage: elsa synth $k" "$T/out" && ok "$k help text" || bad "$k help text"
done
expect 0 "elsa --help lists synth" "$ELSA" --help
grep -q "synth" "$T/out" && ok "synth in elsa --help" || bad "synth not in elsa --help"

# usage errors: exit 1
expect 1 "no kind" "$ELSA" synth
expect 1 "unknown kind" "$ELSA" synth pyramid -o "$T/x"
grep -q "unknown kind 'pyramid'" "$T/err" && ok "unknown kind message" || bad "unknown kind message"
expect 1 "no -o" "$ELSA" synth faces
expect 1 "--subjects 0" "$ELSA" synth faces --subjects 0 -o "$T/x"
expect 1 "--subjects abc" "$ELSA" synth faces --subjects abc -o "$T/x"
expect 1 "--vertices 5" "$ELSA" synth faces --vertices 5 -o "$T/x"
expect 1 "--vertices 10k" "$ELSA" synth bend --vertices 10k -o "$T/x"
expect 1 "--expressions sad" "$ELSA" synth faces --expressions neutral,sad -o "$T/x"
expect 1 "--format stl" "$ELSA" synth faces --format stl -o "$T/x"
expect 1 "--angle 200" "$ELSA" synth arm --angle 200 -o "$T/x"
expect 1 "--stretch -1" "$ELSA" synth torus-barrel --stretch -1 -o "$T/x"
expect 1 "--steps 1" "$ELSA" synth bend --steps 1 -o "$T/x"
expect 1 "option of another kind" "$ELSA" synth icosahedron --subjects 3 -o "$T/x"
expect 1 "unknown option" "$ELSA" synth faces --frobnicate -o "$T/x"
expect 1 "extra argument" "$ELSA" synth faces extra -o "$T/x"
[ -e "$T/x" ] && bad "a failed run created its output" || ok "failed runs create nothing"
# an existing non-empty folder: exit 1 (usage) unless --force, and untouched
mkdir "$T/full"; echo keep >"$T/full/keep.txt"
expect 1 "existing non-empty folder" "$ELSA" synth icosahedron -o "$T/full"
grep -q "not empty" "$T/err" && ok "non-empty message" || bad "non-empty message"
[ -f "$T/full/keep.txt" ] && ok "non-empty folder untouched" || bad "folder was touched"
echo x >"$T/afile"
expect 1 "output is a file" "$ELSA" synth icosahedron -o "$T/afile"
expect 0 "--force replaces it" "$ELSA" synth icosahedron --force -q -o "$T/full"
[ ! -f "$T/full/keep.txt" ] && [ -f "$T/full/regular.ply" ] && ok "replaced" || bad "--force did not replace"
ls "$T" | grep -q 'old-\|tmp-' && bad "old or temporary folder left" || ok "nothing left behind"
# missing ICT model folder: exit 4 (I/O)
expect 4 "missing ICT model" "$ELSA" synth ict --model "$T/no-such-model" -o "$T/ict"
grep -q "no-such-model" "$T/err" && ok "ict message names the folder" || bad "ict message"
[ -e "$T/ict" ] && bad "ict created output" || ok "ict created nothing"
# more identities asked for than the model has: a usage error (exit 1)
mkdir -p "$T/tiny-model" && : >"$T/tiny-model/identity000.obj" && : >"$T/tiny-model/identity001.obj"
expect 1 "ict --identities beyond the model" "$ELSA" synth ict --model "$T/tiny-model" --identities 5 -o "$T/ict5"
err_has "only 2 identity files, 5 asked for" "the bound named"
[ -e "$T/ict5" ] && bad "ict created output" || ok "nothing created"
# the packed ICT model shipped with elsa: no data needed
expect 0 "ict from the shipped model" "$ELSA" synth ict --subjects 2 --identities 4 -q -o "$T/ictp"
[ "$(ls "$T/ictp" | grep -c '\.ply$')" -eq 6 ] && ok "2 subjects x 3 expressions" || bad "ict files"
expect 0 "an ict face's counts" "$ELSA" info "$T/ictp/s0001_angry.ply"
out_has "V 11248  E 33538  F 22288  components 1  boundary loops 4" "the ICT face's topology"
expect 1 "--pack without --model" "$ELSA" synth ict --pack "$T/p.h5"
err_has "--pack needs --model DIR" "pack needs the folder"
expect 1 "--pack with -o" "$ELSA" synth ict --model "$T/tiny-model" --pack "$T/p.h5" -o "$T/x"
expect 1 "--pack not .h5" "$ELSA" synth ict --model "$T/tiny-model" --pack "$T/p.dat"
expect 1 "--pack for another kind" "$ELSA" synth faces --pack "$T/p.h5"
expect 4 "--pack a missing folder" "$ELSA" synth ict --model "$T/no-such-model" --pack "$T/p.h5"
[ -e "$T/p.h5" ] && bad "a pack was written" || ok "no pack written"
echo "not a model" >"$T/fake.h5"
expect 2 "a model file that is not HDF5" "$ELSA" synth ict --model "$T/fake.h5" -o "$T/ictf"
err_has "fake.h5: not an HDF5 file" "the file named"
"$ELSA" synth icosahedron -q -o "$T/ico_m" && "$ELSA" import -q -o "$T/store.h5" "$T/ico_m"
expect 2 "an elsa store is no model" "$ELSA" synth ict --model "$T/store.h5" -o "$T/icts"
err_has "attribute format is not 'elsa-ict-face-model'" "says it is not a model"
# an unwritable location: exit 4
expect 4 "unwritable parent" "$ELSA" synth icosahedron -o "$T/no/such/parent/dir"
# with the shared data, ict works
if [ -n "${ELSA_DATA:-}" ] && [ -d "$ELSA_DATA/ict-face" ]; then
    expect 0 "ict --subjects 2" "$ELSA" synth ict --model "$ELSA_DATA/ict-face" --subjects 2 \
        --expressions happy --identities 5 -q -o "$T/ict2"
    head -n 1 "$T/ict2/labels.csv" | grep -q '^name,subject,expression,intensity,w00,w01,w02,w03,w04$' \
        && ok "ict labels header" || bad "ict labels: $(head -n 1 "$T/ict2/labels.csv")"
    [ "$(ls "$T/ict2" | grep -c '\.ply$')" -eq 2 ] && ok "two ict files" || bad "ict files"
    # packing the folder again gives the shipped model's meshes, bit for bit
    expect 0 "--pack the shared folder" "$ELSA" synth ict --model "$ELSA_DATA/ict-face" --pack "$T/re.h5"
    expect 0 "ict from the new pack" "$ELSA" synth ict --model "$T/re.h5" --subjects 2 -q -o "$T/ictre"
    expect 0 "ict from the folder" "$ELSA" synth ict --model "$ELSA_DATA/ict-face" --subjects 2 -q -o "$T/ictfo"
    expect 0 "ict from the shipped pack" "$ELSA" synth ict --subjects 2 -q -o "$T/ictsh"
    diff -r "$T/ictre" "$T/ictfo" >/dev/null && diff -r "$T/ictre" "$T/ictsh" >/dev/null \
        && ok "folder, new pack and shipped pack give identical meshes" || bad "pack differs from the folder"
else
    echo "skipped: ict with data (ELSA_DATA/ict-face absent)"
fi

echo "$fails failure(s)"
[ "$fails" -eq 0 ]
