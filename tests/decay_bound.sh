#!/bin/sh
# decay_bound.sh -- decay = off's bound (split_decay.c) against what decay = on changes on
# the same discretization (a developer tool: the table of docs/accuracy.md).
#
# usage: tests/decay_bound.sh [-b BIN]
# For bend's and photostress's variants: each run twice, decay = off and decay = on, the
# same discretization otherwise; measured = the free tip's largest distance over the run
# in L (bend), the stress history's largest difference over |final stress| (photostress);
# bound = summary.tsv's decay_off_bound of the decay = off run; warned = its warning.
# One markdown table row each.
set -eu
BIN=bin/lcebeam
[ "${1:-}" = -b ] && { BIN=$2; shift 2; }
OUT=$(mktemp -d /tmp/decay_bound.XXXXXX)
trap 'rm -rf "$OUT"' EXIT
row() { # SCENE [KEY=VALUE]
  sc=$1; v=${2:-}
  set -- ; [ -n "$v" ] && set -- --set "$v"
  $BIN run data/$sc.scene "$@" --set decay=off --out "$OUT/off" --force >/dev/null 2>"$OUT/off.err"
  $BIN run data/$sc.scene "$@" --set decay=on --out "$OUT/on" --force >/dev/null 2>&1
  L=$($BIN params data/$sc.scene "$@" | awk '$1=="L"{print $3}')
  b=$(awk -F'\t' '$1=="decay_off_bound"{split($2, a, " "); print a[1]}' "$OUT/off/summary.tsv")
  parts=$(awk -F'\t' '$1=="decay_off_bound"{sub(/^[^(]*\(/, "", $2); sub(/;.*/, "", $2); print $2}' "$OUT/off/summary.tsv")
  w=$(grep -q "decay = off drops" "$OUT/off.err" && echo yes || echo no)
  paste "$OUT/off/history.tsv" "$OUT/on/history.tsv" | awk -F'\t' -v L="$L" -v sc="$sc" -v v="${v:-defaults}" \
    -v b="$b" -v parts="$parts" -v w="$w" '
  /^#/ { next }
  { n++; nc = NF / 2; dx = $2 - $(2 + nc); dy = $3 - $(3 + nc); ds = $4 - $(4 + nc); if (ds < 0) ds = -ds
    d = sqrt(dx * dx + dy * dy) / L; if (d > mt) mt = d; if (ds > ms) ms = ds; last = $(4 + nc) }
  END { if (last < 0) last = -last
    m = sc == "photostress" ? ms / last : mt
    printf "| %s | %s | %.2e | %.2e (%s) | %.2f | %s |\n", sc, v, m, b, parts, b / m, w }'
}
echo "| scene | variant | measured | bound (cis, heat) | bound/measured | warned |"
echo "|---|---|---|---|---|---|"
for v in "" J=40 J=4000 h=5e-6 h=20e-6 h=50e-6 h=200e-6 alpha=0.3 effects=thermal effects=chemical; do row bend $v; done
for v in J=400 J=1000 h_c=5 h_c=25; do row photostress $v; done
