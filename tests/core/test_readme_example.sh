#!/bin/sh
# README's library example, exactly as README.md shows it: the C program of
# the section "The library" and the commands of its sh block, run section by
# section ("# from the build tree", "# installed", "# static"), against the
# build tree and against a `meson install --destdir` tree (pkg-config sees
# it through a shim that redefines the prefix).  Then the program's error
# paths: a missing file (exit 4) and a broken one (exit 2), one message
# each, no crash.
# Usage: test_readme_example.sh README.md BUILD_DIR [SANITIZE]
set -u
readme=$1
build=$2
sanitize=${3:-none}
for tool in cc pkg-config meson awk; do
    command -v "$tool" >/dev/null || { echo "skipped: no $tool"; exit 77; }
done
T=$(mktemp -d "${TMPDIR:-/tmp}/elsa-readme-XXXXXX")
trap 'rm -rf "$T"' EXIT
fails=0
ok() { echo "ok: $1"; }
bad() { echo "FAIL: $1"; fails=$((fails + 1)); }

awk '/^## The library/ {lib = 1} lib && /^```c$/ {c = 1; next} c && /^```$/ {exit} c' \
    "$readme" >"$T/example.c"
awk '/^## The library/ {lib = 1} lib && /^```sh$/ {s = 1; next} s && /^```$/ {exit} s' \
    "$readme" >"$T/commands.sh"
grep -q 'int main' "$T/example.c" && ok "the C example extracted" || { bad "no C example"; exit 1; }
awk -v dir="$T" '/^# / {n++; f = dir "/section" n ".sh"; printf "" > f; next} {print > f}' \
    "$T/commands.sh"
[ -f "$T/section3.sh" ] && ok "three command sections" || { bad "command sections"; exit 1; }

# the inputs the commands name, and the build tree where they expect it
ln -s "$(cd "$build" && pwd)" "$T/build"
cat >"$T/in.obj" <<'EOM'
v 1 0 0
v -1 0 0
v 0 1.2 0
v 0 -1 0
v 0 0 0.9
v 0 0 -1.1
f 1 3 5
f 3 2 5
f 2 4 5
f 4 1 5
f 3 1 6
f 2 3 6
f 4 2 6
f 1 4 6
EOM
printf 'v 0 0 0\nf 1 2 3\n' >"$T/broken.obj"
mkdir "$T/bin"
if [ "$sanitize" != none ]; then # the library was built with these: so must the program be
    real_cc=$(command -v cc)
    printf '#!/bin/sh\nexec "%s" -fsanitize=%s "$@"\n' "$real_cc" "$sanitize" >"$T/bin/cc"
    chmod +x "$T/bin/cc"
fi

# run_section N DESCRIPTION: the commands of section N in a fresh shell in $T
run_section() {
    rm -f "$T/example" "$T/out.obj"
    (cd "$T" && PATH="$T/bin:$PATH" sh -e "./section$1.sh") >"$T/out" 2>"$T/err"
    rc=$?
    if [ $rc -ne 0 ]; then
        bad "$2: exit $rc"; cat "$T/out" "$T/err"; return 1
    fi
    grep -q '^out.obj: max_rel ' "$T/out" && [ -s "$T/out.obj" ] && ok "$2: compiled, ran, wrote out.obj" \
        || { bad "$2: no result"; cat "$T/out" "$T/err"; return 1; }
}

# the error paths of the program: one message, the exit status of the error
errors() {
    (cd "$T" && env "$@" ./example missing.obj o.obj) >"$T/out" 2>"$T/err"
    rc=$?
    [ $rc -eq 4 ] && grep -q 'missing.obj: cannot open' "$T/err" && [ "$(wc -l <"$T/err")" -eq 1 ] \
        && ok "a missing file: exit 4, named" || { bad "missing file: exit $rc"; cat "$T/err"; }
    (cd "$T" && env "$@" ./example broken.obj o.obj) >"$T/out" 2>"$T/err"
    rc=$?
    [ $rc -eq 2 ] && grep -q 'broken.obj: ' "$T/err" && ok "a broken file: exit 2, named" \
        || { bad "broken file: exit $rc"; cat "$T/err"; }
    [ ! -e "$T/o.obj" ] && ok "nothing written on error" || bad "output written on error"
}

if run_section 1 "build tree"; then
    errors LD_LIBRARY_PATH="$T/build/lib"
fi

# installed into a destdir tree
dest=$T/dest
if meson install -C "$build" --no-rebuild --destdir "$dest" >"$T/install.log" 2>&1; then
    ok "meson install --destdir"
else
    bad "meson install"; tail -n 20 "$T/install.log"; exit 1
fi
pc=$(find "$dest" -name elsa.pc | head -n 1)
[ -n "$pc" ] || { bad "no elsa.pc installed"; exit 1; }
export PKG_CONFIG_PATH="$(dirname "$pc")"
prefix=$(pkg-config --variable=prefix elsa)
real_pc=$(command -v pkg-config)
printf '#!/bin/sh\nexec "%s" --define-variable=prefix="%s" "$@"\n' "$real_pc" "$dest$prefix" \
    >"$T/bin/pkg-config"
chmod +x "$T/bin/pkg-config"
libdir=$(PATH="$T/bin:$PATH" pkg-config --variable=libdir elsa)
export LD_LIBRARY_PATH="$libdir"
if run_section 2 "installed"; then
    errors
fi
if run_section 3 "static"; then
    ldd "$T/example" 2>/dev/null | grep -q libelsa && bad "static: linked to libelsa.so" \
        || ok "static: no libelsa.so needed"
    errors LD_LIBRARY_PATH=
fi

echo "$fails failed"
[ "$fails" -eq 0 ]
