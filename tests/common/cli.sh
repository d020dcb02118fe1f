# The shared harness of the command-line tests, sourced by each script after
# setting ELSA (the program) and CLI_NAME (names the temporary folder):
#   ELSA=$1; CLI_NAME=stats; . "$(dirname "$0")/../common/cli.sh"
# gives $T (a temporary folder removed on exit), the failure count $fails,
# and the checks below.  Set CLI_ONE_LINE=1 to also require that every
# failing command says so in one "elsa <cmd>: ..." line on stderr (plus the
# "try --help" hint for usage errors).
set -u
T=$(mktemp -d "${TMPDIR:-/tmp}/elsa-${CLI_NAME:-cli}-XXXXXX")
trap 'rm -rf "$T"' EXIT
fails=0
ok() { echo "ok: $1"; }
bad() { echo "FAIL: $1"; fails=$((fails + 1)); }
# expect CODE DESCRIPTION command...: the exit status; stdout and stderr of
# the command are kept in $T/out and $T/err
expect() {
    want=$1; what=$2; shift 2
    "$@" >"$T/out" 2>"$T/err"
    got=$?
    if [ "$got" -ne "$want" ]; then
        bad "$what: exit $got, wanted $want"; cat "$T/out" "$T/err"; return
    fi
    ok "$what (exit $got)"
    if [ "${CLI_ONE_LINE:-0}" = 1 ] && [ "$want" -ne 0 ]; then
        lines=$(wc -l <"$T/err")
        max=1; [ "$want" -eq 1 ] && max=2
        if [ "$lines" -lt 1 ] || [ "$lines" -gt "$max" ] ||
            ! head -n 1 "$T/err" | grep -q '^elsa [a-z-]*: '; then
            bad "$what: message is not one 'elsa <cmd>: ...' line:"; cat "$T/err"
        else echo "   $(head -n 1 "$T/err")"; fi
    fi
}
# has FILE PATTERN DESCRIPTION
has() { grep -q -- "$2" "$1" && ok "$3" || { bad "$3: no '$2' in $(cat "$1")"; }; }
# err_has / out_has TEXT DESCRIPTION: the last command's stderr / stdout
err_has() { grep -q -- "$1" "$T/err" && ok "$2" || { bad "$2: stderr lacks '$1'"; cat "$T/err"; }; }
out_has() { grep -q -- "$1" "$T/out" && ok "$2" || { bad "$2: stdout lacks '$1'"; cat "$T/out"; }; }
# exists FILE DESCRIPTION: FILE is there and not empty
exists() { [ -s "$1" ] && ok "$2" || bad "$2: $1 missing or empty"; }
# json_ok DESCRIPTION: the last command's stdout is valid JSON
json_ok() { python3 -c 'import json,sys; json.load(open(sys.argv[1]))' "$T/out" 2>/dev/null \
    && ok "$1: valid JSON" || { bad "$1: invalid JSON"; cat "$T/out"; }; }
