#!/bin/sh
# bifurcation.sh -- the bifurcation diagram from a sweep over J (data/bifurcation*.sweep): for
# every point the envelope of the tip (half the range of tip y in 2-s windows), its final
# amplitude (the last 10 s), its growth rate at the end, and the saturation law of the
# envelope: with sigma of the analysis (`lcebeam stability` at the point's J),
#   d ln A/dt = sigma - c A^p      (c > 0: the growth falls with amplitude, supercritical;
#                                   p = 2 is the smooth Hopf normal form, A* ~ sigma^(1/2)),
# c and p from log(sigma - g) against log A over the windows where the growth g has fallen
# by 10 % to 90 % of sigma.  Then amplitude ~ (J - J_c)^beta from the saturated points
# above J_c.  Each point's own scene is rebuilt from its summary.tsv (every key in
# force), so the script serves any sweep over J of a dynamic scene.  Writes
# DIR/bifurcation.tsv, DIR/envelope_*.tsv and the figure OUT; prints a summary.
# usage: plots/bifurcation.sh DIR [OUT] [BIN]
#   DIR  the sweep's folder (its points name their scene: there is no scene argument)
#   OUT  the figure to write, a .png; default plots/bifurcation.png, the committed figure
#        of data/bifurcation_sustained.sweep (docs/stability.md names the others)
#   BIN  the program, default bin/lcebeam
#   FITREL=0.15 in the environment: the figure's fit, and a second beta printed, only
#   over J < J_c (1 + FITREL).  Not run by `make plots` (the sweeps take minutes).
set -eu
usage() { echo "usage: plots/bifurcation.sh DIR [OUT.png] [BIN]" >&2; exit 2; }
[ $# -ge 1 ] && [ $# -le 3 ] || usage
DIR=$1
OUT=${2:-plots/bifurcation.png}
case $OUT in
*.png) ;;
*) echo "bifurcation.sh: OUT is the figure to write (a .png), not '$OUT'" >&2; usage ;;
esac
BIN=${3:-bin/lcebeam}
export OPENBLAS_NUM_THREADS=1
KEYS=$("$BIN" params data/oscill.scene | awk '!/^#/ && NF {print $1}')
# the point's scene: its summary's lines for the scene keys, as "key = value"
point_scene() {
  echo "$KEYS" | awk -F'\t' 'NR == FNR {k[$1] = 1; next} ($1 in k) {print $1 " = " $2}' - "$1/summary.tsv" > "$1/point.scene"
}
first=$(ls -d "$DIR"/points/*/ | head -1)
point_scene "$first"
range=$(for d in "$DIR"/points/*/; do awk -F'\t' '$1=="J" {print $2}' "$d/summary.tsv"; done | \
  awk 'NR == 1 {lo = hi = $1} {if ($1 < lo) lo = $1; if ($1 > hi) hi = $1} END {printf "%g:%g", lo / 2, hi * 2}')
"$BIN" stability "$first/point.scene" --set tol=0 --find J=$range --out "$DIR/stability" --force 2>/dev/null   # tol = 0: on the runs' own mesh
Jc=$(awk -F'\t' '$1=="critical_J_fine" {print $2}' "$DIR/stability/summary.tsv")
rm -f "$DIR/envelope_small.tsv" "$DIR/envelope_large.tsv"
printf "# J\ttip_angle0\tA_final_m\tgrowth_end_per_s\tsigma_per_s\tp_fit\tc_fit\tA_star_m\n" > "$DIR/bifurcation.tsv"
for d in "$DIR"/points/*/; do
  [ -f "$d/summary.tsv" ] || continue
  [ -f "$d/history.tsv" ] || { echo "bifurcation.sh: $d has no history.tsv: the sweep's spec needs keep = history" >&2; exit 2; }
  J=$(awk -F'\t' '$1=="J" {print $2}' "$d/summary.tsv")
  a0=$(awk -F'\t' '$1=="tip_angle0" {print $2}' "$d/summary.tsv")
  point_scene "$d"
  sig=$("$BIN" stability "$d/point.scene" --set tol=0 --out "$d/stability" --force 2>/dev/null && \
        awk -F'\t' '$1=="leading_sigma_per_s" {print $2}' "$d/stability/summary.tsv" || echo nan)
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
awk -F'\t' '!/^#/ { printf "J %7.1f tip_angle0 %6.3f: A_final %.5f L, growth at the end %+.5f 1/s (sigma %+.5f)", $1, $2, $3 / 5e-3, $4, $5
    if ($6 > 0) printf "; saturation p %.2f, A* %.4f L", $6, $8 / 5e-3
    printf "\n" }' "$DIR/bifurcation.sorted"
# beta from the saturated points above J_c (growth at the end within 1e-3 1/s)
awk -F'\t' -v Jc=$Jc '!/^#/ && $1 > Jc && $4 < 1e-3 && $4 > -1e-3 && !seen[$1]++ {
    x = log($1 - Jc); y = log($3); n++; sx += x; sy += y; sxx += x * x; sxy += x * y }
  END { if (n >= 2) { b = (n * sxy - sx * sy) / (n * sxx - sx * sx); printf "amplitude ~ (J - J_c)^beta over %d saturated J: beta = %.3f\n", n, b } }' \
  "$DIR/bifurcation.sorted"
FITMAX=1e300
if [ -n "${FITREL:-}" ]; then
  FITMAX=$(awk -v j=$Jc -v r=$FITREL 'BEGIN {printf "%.17g", j * (1 + r)}')
  awk -F'\t' -v Jc=$Jc -v m=$FITMAX '!/^#/ && $1 > Jc && $1 < m && $4 < 1e-3 && $4 > -1e-3 && !seen[$1]++ {
      x = log($1 - Jc); y = log($3); n++; sx += x; sy += y; sxx += x * x; sxy += x * y }
    END { if (n >= 2) { b = (n * sxy - sx * sy) / (n * sxx - sx * sx); printf "near onset (J < %.6g): beta = %.3f over %d saturated J\n", m, b, n } }' \
    "$DIR/bifurcation.sorted"
fi
awk -F'\t' '!/^#/ && $6 > 0 {n++; s += $6} END {if (n) printf "saturation exponent p over %d runs: mean %.2f (1/p = %.3f)\n", n, s / n, n / s}' \
  "$DIR/bifurcation.sorted"
scene=$(awk -F'\t' '$1=="scene" {print $2; exit}' "$first/summary.tsv")
tend=$(awk -F'\t' '$1=="t_end" {print $2; exit}' "$first/summary.tsv")
logx=$(echo "$range" | awk -F: '{print ($2 / $1 > 12) ? 1 : 0}')
gnuplot -e "dir='$DIR'; Jc=$Jc; out='$OUT'; scene='$scene'; tend=$tend; fitmax=$FITMAX; logx=$logx" plots/bifurcation.gp
echo "figure: $OUT"
