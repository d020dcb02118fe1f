#!/bin/sh
# run_all.sh: runs every analysis program of the paper's experiments into one
# folder and writes OUTDIR/index.md linking their summaries.
#
#   analysis/run_all.sh OUTDIR [BUILDDIR]
#
# BUILDDIR: the meson build folder (default $ELSA_BUILD, else build/ beside
# this script's folder).  Programs not built there are listed as missing.
# Real data: $ELSA_DATA, else the folder meson was configured with.
# FIG_SETS=hand makes fig12_error_curves skip the horse (its 100 frames of
# 8,431 vertices take the longest of all).
# Exit status: 0 when every program that was found succeeded, else 1.
set -u
if [ $# -lt 1 ] || [ $# -gt 2 ]; then
    echo "usage: $0 OUTDIR [BUILDDIR]" >&2
    exit 1
fi
out=$1
here=$(cd "$(dirname "$0")" && pwd)
build=${2:-${ELSA_BUILD:-$here/../build}}
bin=$build/analysis
mkdir -p "$out" || exit 1
index=$out/index.md
tmp=$out/.index.md.$$
# program  summary file  what
progs="fig01_icosahedra:fig01_summary.md:Fig. 1 two icosahedra, same lengths
fig03_arm:fig03_summary.md:Fig. 3 arm: LBS vs length-preserving bend, in-betweens
fig04_bilinear:fig04_summary.md:Fig. 4 bilinear interpolation of four hand poses
fig05_barycentric:fig05_summary.md:Fig. 5 barycentric spline through three poses
fig06_10_expressions:fig06_10_summary.md:Figs. 6/10 mean face and expression changes
barbells:barbells.md:Fig. 7 barbells: Procrustes vs edge lengths
fig09_pca_scatter:fig09_summary.md:Fig. 9 PCA scores of faces by expression
fig11_conformal:fig11_summary.md:Fig. 11 conformal maps as morphs
fig12_error_curves:fig12_summary.md:Fig. 12 error curves along sequences
table1_sizes:table1_summary.md:Table 1 sizes, times, closure energy
sec6_torus_barrel:sec6_summary.md:Section 6 torus-barrel, lengths vs squared lengths"
{
    echo "# elsa: the paper's experiments"
    echo
    echo "Written by \`analysis/run_all.sh\` on $(date -u '+%Y-%m-%d %H:%M UTC') from $bin."
    echo "Logs: \`<program>.log\` in this folder."
    echo
    echo "| experiment | program | status | time (s) |"
    echo "|---|---|---|---|"
} > "$tmp"
status=0
echo "$progs" | while IFS=: read -r prog summary what; do
    if [ ! -x "$bin/$prog" ]; then
        echo "run_all: $prog: not built in $bin" >&2
        echo "| $what | \`$prog\` | not built | |" >> "$tmp"
        continue
    fi
    echo "run_all: $prog ..." >&2
    start=$(date +%s)
    if "$bin/$prog" "$out" > "$out/$prog.log" 2>&1; then
        st=ok
    else
        st="FAILED (exit $?, see $prog.log)"
        echo "run_all: $prog failed: $(tail -n 1 "$out/$prog.log")" >&2
        touch "$out/.run_all_failed"
    fi
    secs=$(( $(date +%s) - start ))
    if [ -f "$out/$summary" ]; then
        echo "| [$what]($summary) | \`$prog\` | $st | $secs |" >> "$tmp"
    else
        echo "| $what | \`$prog\` | $st (no summary) | $secs |" >> "$tmp"
    fi
    echo "run_all: $prog: $st, ${secs} s" >&2
done
if [ -f "$out/.run_all_failed" ]; then
    rm -f "$out/.run_all_failed"
    status=1
fi
mv "$tmp" "$index"
echo "run_all: $index"
exit $status
