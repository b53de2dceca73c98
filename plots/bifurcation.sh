#!/bin/sh
# bifurcation.sh -- the bifurcation diagram from a sweep of data/bifurcation.sweep: for
# every point the envelope of the tip (half the range of tip y in 2-s windows), its final
# amplitude (the last 10 s), its growth rate at the end, and the saturation law of the
# envelope: with sigma of the analysis (`lcebeam stability` at the point's J),
#   d ln A/dt = sigma - c A^p      (c > 0: the growth falls with amplitude, supercritical;
#                                   p = 2 is the smooth Hopf normal form, A* ~ sigma^(1/2)),
# c and p from log(sigma - g) against log A over the windows where the growth g has fallen
# by 10 % to 90 % of sigma.  Then amplitude ~ (J - J_c)^beta from the saturated points
# above J_c.  Writes DIR/bifurcation.tsv, DIR/envelope_*.tsv, plots/bifurcation.png; prints
# a summary.
# usage: plots/bifurcation.sh DIR [BIN]     (DIR: the sweep's folder)
set -eu
DIR=$1
BIN=${2:-bin/lcebeam}
S="--set decay=on --set tau=1 --set damping=0.5 --set alpha=1.2"
OPENBLAS_NUM_THREADS=1 "$BIN" stability data/oscill.scene $S --find J=100:1e5 --out "$DIR/stability" \
  --force 2>/dev/null
Jc=$(awk -F'\t' '$1=="critical_J" {print $2}' "$DIR/stability/summary.tsv")
rm -f "$DIR/envelope_small.tsv" "$DIR/envelope_large.tsv"
printf "# J\ttip_angle0\tA_final_m\tgrowth_end_per_s\tsigma_per_s\tp_fit\tc_fit\tA_star_m\n" > "$DIR/bifurcation.tsv"
for d in "$DIR"/points/*/; do
  [ -f "$d/summary.tsv" ] || continue
  J=$(awk -F'\t' '$1=="J" {print $2}' "$d/summary.tsv")
  a0=$(awk -F'\t' '$1=="tip_angle0" {print $2}' "$d/summary.tsv")
  sig=$(OPENBLAS_NUM_THREADS=1 "$BIN" stability data/oscill.scene $S --set J=$J --out "$d/stability" --force \
        2>/dev/null && awk -F'\t' '$1=="leading_sigma_per_s" {print $2}' "$d/stability/summary.tsv" || echo nan)
  env=$(awk -v a=$a0 -v d="$DIR" 'BEGIN {print d (a < -0.5 ? "/envelope_large.tsv" : "/envelope_small.tsv")}')
  awk -F'\t' -v J=$J -v a0=$a0 -v sig=$sig -v env="$env" '!/^#/ {
      w = int($1 / 2); if (!(w in mx) || $3 > mx[w]) mx[w] = $3; if (!(w in mn) || $3 < mn[w]) mn[w] = $3; T = $1 }
    END {
      nw = int(T / 2); for (w = 0; w < nw; w++) { A[w] = (mx[w] - mn[w]) / 2; printf "%s\t%s\t%g\t%.9g\n", J, a0, 2 * w + 1, A[w] >> env }
      printf "\n\n" >> env
      af = 0; for (w = nw - 5; w < nw; w++) af += A[w] / 5
      n = 0; sx = sy = sxx = sxy = 0
      for (w = nw - 20; w < nw; w++) { x = 2 * w + 1; y = log(A[w]); n++; sx += x; sy += y; sxx += x * x; sxy += x * y }
      ge = (n * sxy - sx * sy) / (n * sxx - sx * sx)
      # the saturation law: sigma - g = c A^p where g fell by 10 %..90 % of sigma (t >= 20 s)
      n = 0; sx = sy = sxx = sxy = 0
      for (w = 11; w < nw - 1 && sig > 0; w++) { g = (log(A[w + 1]) - log(A[w - 1])) / 4; f = (sig - g) / sig
        if (f > 0.1 && f < 0.9) { x = log(A[w]); y = log(sig - g); n++; sx += x; sy += y; sxx += x * x; sxy += x * y } }
      p = n >= 3 ? (n * sxy - sx * sy) / (n * sxx - sx * sx) : 0; c = n >= 3 ? exp((sy - p * sx) / n) : 0
      as = (p > 0 && c > 0) ? exp(log(sig / c) / p) : 0
      printf "%s\t%s\t%.9g\t%.6g\t%s\t%.4g\t%.4g\t%.6g\n", J, a0, af, ge, sig, p, c, as }' \
    "$d/history.tsv" >> "$DIR/bifurcation.tsv"
done
sort -g -o "$DIR/bifurcation.sorted" "$DIR/bifurcation.tsv"
echo "J_c (analysis) = $Jc W/m^2"
awk -F'\t' '!/^#/ { printf "J %7.1f tip_angle0 %5.2f: A_final %.4f L, growth at the end %+.5f 1/s (sigma %+.5f)", $1, $2, $3 / 5e-3, $4, $5
    if ($6 > 0) printf "; saturation p %.2f, A* %.4f L", $6, $8 / 5e-3
    printf "\n" }' "$DIR/bifurcation.sorted"
# beta from the saturated points above J_c (growth at the end within 1e-3 1/s)
awk -F'\t' -v Jc=$Jc '!/^#/ && $1 > Jc && $4 < 1e-3 && $4 > -1e-3 && !seen[$1]++ {
    x = log($1 - Jc); y = log($3); n++; sx += x; sy += y; sxx += x * x; sxy += x * y }
  END { if (n >= 2) { b = (n * sxy - sx * sy) / (n * sxx - sx * sx); printf "amplitude ~ (J - J_c)^beta over %d saturated J: beta = %.3f\n", n, b } }' \
  "$DIR/bifurcation.sorted"
awk -F'\t' '!/^#/ && $6 > 0 {n++; s += $6} END {if (n) printf "saturation exponent p over %d runs: mean %.2f (1/p = %.3f)\n", n, s / n, n / s}' \
  "$DIR/bifurcation.sorted"
gnuplot -e "dir='$DIR'; Jc=$Jc" plots/bifurcation.gp
echo "figure: plots/bifurcation.png"
