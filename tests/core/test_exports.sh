#!/bin/sh
# libelsa.so exports the public API only (lib/elsa.map): every defined
# dynamic symbol is elsa_*, and the ones programs call are there.
# Usage: test_exports.sh PATH/TO/libelsa.so
set -u
so=$1
command -v nm >/dev/null || { echo "skipped: no nm"; exit 77; }
syms=$(nm -D --defined-only "$so" | awk '{print $3}') || { echo "FAIL: nm $so"; exit 1; }
others=$(printf '%s\n' "$syms" | grep -v '^elsa_' | grep -v '^$')
n=$(printf '%s\n' "$syms" | grep -c '^elsa_')
if [ -n "$others" ]; then
    echo "FAIL: exported beyond elsa_*:"; printf '%s\n' "$others" | head; exit 1
fi
for f in elsa_context_alloc elsa_embed elsa_mesh_read elsa_store_open elsa_stats_pca_run; do
    printf '%s\n' "$syms" | grep -qx "$f" || { echo "FAIL: $f not exported"; exit 1; }
done
echo "ok: $n symbols, all elsa_*"
