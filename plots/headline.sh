#!/bin/sh
# headline.sh -- the headline numbers of the scenes from the default runs in DIR (run by
# make_plots.sh): saturation stress and time to 95% of it for each photostress variant,
# tip at 3 s for each bend variant, oscillation frequency and steady amplitude, the limit
# cycle of oscill_sustained from both starts (from their cycles.tsv).  Writes
# data/headline.md.
# usage: plots/headline.sh DIR [OUT]      (OUT: instead of data/headline.md)
set -eu
P=${1:-build/paper}
OUT=${2:-data/headline.md}
{
echo "| run | quantity | value |"
echo "|---|---|---|"
for v in photostress photostress_J1000 photostress_air; do
  [ -f $P/$v/history.tsv ] || continue
  awk -F'\t' -v v=$v '!/^#/ {n++; t[n]=$1; s[n]=$4} END { sat=s[n];
    for (i=1;i<=n;i++) if (s[i] >= 0.95*sat) { a=i; break }
    t95 = t[a-1] + (0.95*sat - s[a-1]) * (t[a]-t[a-1]) / (s[a]-s[a-1]);
    printf "| %s | saturation stress (t = %g s) | %.2f kPa |\n| %s | t95 (95%% of saturation) | %.2f s |\n", v, t[n], sat/1e3, v, t95 }' $P/$v/history.tsv
done
for v in bend bend_chemical bend_thermal; do
  [ -f $P/$v/history.tsv ] || continue
  awk -F'\t' -v v=$v '!/^#/ && $1==3 {printf "| %s | tip at t = 3 s (x, y), tip angle | (%.4f, %.4f) mm, %.4f rad |\n", v, $2*1e3, $3*1e3, $10}' $P/$v/history.tsv
done
if [ -f $P/oscill/history.tsv ]; then
  awk -F'\t' '!/^#/ {n++; t[n]=$1; y[n]=$3; E[n]=$9} END {
    T=t[n]; c=0; for (i=2;i<=n;i++) if (t[i] > T-2 && y[i-1] < 0 && y[i] >= 0) {
      tc = t[i-1] - y[i-1]*(t[i]-t[i-1])/(y[i]-y[i-1]); if (!c) t0=tc; t1=tc; c++ }
    mx=-1e9; mn=1e9; for (i=1;i<=n;i++) if (t[i] >= T-1) { if (y[i]>mx) mx=y[i]; if (y[i]<mn) mn=y[i] }
    printf "| oscill | frequency (last 2 s) | %.3f Hz |\n", (c-1)/(t1-t0);
    printf "| oscill | steady tip amplitude (last 1 s, (max-min)/2 of tip y) | %.4f mm |\n", (mx-mn)/2*1e3;
    printf "| oscill | total energy at t = %g s | %.4g nJ |\n", T, E[n]*1e9 }' $P/oscill/history.tsv
fi
for v in oscill_sustained oscill_sustained_03; do
  [ -f $P/$v/cycles.tsv ] || continue
  awk -F'\t' -v v=$v '!/^#/ {n++; P[n]=$2; A[n]=$5; L[n]=$6; D[n]=$7} END { k = 20; p = a = l = d = 0;
    for (i = n-k+1; i <= n; i++) { p += P[i]; a += A[i]; l += L[i]; d += D[i] }
    printf "| %s | limit cycle (last %d cycles): frequency; tip amplitude | %.4f Hz; %.4f mm |\n", v, k, k/p, a/k*1e3;
    printf "| %s | light work, dissipation per cycle (last %d) | %.2f pJ, %.2f pJ |\n", v, k, l/k*1e12, d/k*1e12 }' $P/$v/cycles.tsv
done
} > "$OUT"
cat "$OUT"
