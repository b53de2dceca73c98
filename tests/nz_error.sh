#!/bin/sh
# nz_error.sh -- the through-thickness discretization error against n_z (a developer tool:
# the measurements behind photochem.c's n_z error model and its warning; docs/accuracy.md).
#
# usage: tests/nz_error.sh [-b BIN] [SCENE [KEY=VALUE...]]      (default: bend)
# For h = 10, 20, 50, 100, 200 um and n_z = 2 .. 48 (everything else as the scene says),
# against n_z = 96: the largest error over the run of the probe's spontaneous curvature
# (kappa_s_probe, relative to its largest value) and of the tip (relative to L), with the
# layer's optical thickness dz/d = h/(d n_z).  One line each: h n_z dz/d e_kappa e_tip.
set -eu
BIN=bin/lcebeam
[ "${1:-}" = -b ] && { BIN=$2; shift 2; }
SCENE=${1:-bend}
[ $# -gt 0 ] && shift
OUT=$(mktemp -d /tmp/nz_error.XXXXXX)
trap 'rm -rf "$OUT"' EXIT
sets() { for kv in "$@"; do printf ' --set %s' "$kv"; done; }
d=$($BIN params data/$SCENE.scene $(sets "$@") | awk '$1=="d"{print $3}')
L=$($BIN params data/$SCENE.scene $(sets "$@") | awk '$1=="L"{print $3}')
echo "# $SCENE $*: h n_z dz/d e_kappa e_tip/L"
for h in 10e-6 20e-6 50e-6 100e-6 200e-6; do
  # shellcheck disable=SC2046
  $BIN run data/$SCENE.scene $(sets "$@" h=$h n_z=96) --out "$OUT/ref" --force >/dev/null 2>&1
  for nz in 2 3 4 6 8 12 16 24 32 48; do
    # shellcheck disable=SC2046
    $BIN run data/$SCENE.scene $(sets "$@" h=$h n_z=$nz) --out "$OUT/run" --force >/dev/null 2>&1
    paste "$OUT/run/history.tsv" "$OUT/ref/history.tsv" | awk -F'\t' -v h=$h -v nz=$nz -v d=$d -v L=$L '
      NR == 1 { n = NF / 2; for (i = 1; i <= n; i++) { c = $i; sub(/^# /, "", c); col[c] = i }; next }
      /^#/ { next }
      { k = col["kappa_s_probe"]; a = $k; b = $(k + n); e = a - b; if (e < 0) e = -e; if (e > ek) ek = e
        if (b < 0) b = -b; if (b > km) km = b
        x = col["tip_x"]; y = col["tip_y"]
        t = sqrt(($x - $(x + n))^2 + ($y - $(y + n))^2) / L; if (t > et) et = t }
      END { printf "%g %d %.4g %.3e %.3e\n", h, nz, h / (d * nz), ek / km, et }'
  done
done
