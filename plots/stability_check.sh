#!/bin/sh
# stability_check.sh -- the cross-checks of `lcebeam stability` that are too long for the
# test suite (docs/stability.md quotes their output):
#   1. speed: the first Hopf point by the analysis (user CPU; instruction count when
#      valgrind is installed, the stable measure on a shared machine);
#   2. the same threshold by a bisection of time runs of the program from the scene's own
#      initial state (each run 40 s; the growth rate of the tip envelope over [16, 40] s),
#      from the bracket [500, 1000] W/m^2 until the bracket is 1 % of its midpoint; user CPU
#      of every run summed;
#   3. the onset frequency against the run just above the threshold (its last 20 s);
#   4. the threshold on refined discretizations.
# Scene: oscill on 16 elements with decay = on, tau = 1 s, damping = 0.5 1/s, alpha = 1.2 rad.
# usage: plots/stability_check.sh [BIN] [DIR]      (defaults bin/lcebeam, build/stability_check)
set -eu
BIN=${1:-bin/lcebeam}
DIR=${2:-build/stability_check}
mkdir -p "$DIR"
S="--set n_s=16 --set mesh_grade=10 --set decay=on --set tau=1 --set damping=0.5 --set alpha=1.2"   # 16 graded elements: the mesh docs/stability.md quotes (oscill ships 20); the runs and the analysis on the same mesh (critical_J_fine: its own answer, not the extrapolation)
export OPENBLAS_NUM_THREADS=1
ucpu() { awk '/^USER/ {print $2 + $3}' "$1"; }   # user + sys seconds from time's output

echo "== 1. the analysis: lcebeam stability --find J=100:1e5 (first crossing)"
/usr/bin/time -f "USER %U %S" -o "$DIR/find.time" "$BIN" stability data/oscill.scene $S \
  --find J=100:1e5 --out "$DIR/find" --force 2>/dev/null
Jc=$(awk -F'\t' '$1=="critical_J_fine" {print $2}' "$DIR/find/summary.tsv")
fc=$(awk -F'\t' '$1=="critical_freq_Hz_fine" {print $2}' "$DIR/find/summary.tsv")
printf "J_c = %.6f W/m^2, onset %.6f Hz, CPU %.3f s (%s evaluations)\n" "$Jc" "$fc" \
  "$(ucpu "$DIR/find.time")" "$(awk -F'\t' '$1=="evaluations" {print $2}' "$DIR/find/summary.tsv")"
if command -v valgrind >/dev/null 2>&1; then
  valgrind --tool=callgrind --callgrind-out-file="$DIR/find.cg" "$BIN" stability data/oscill.scene $S \
    --find J=100:1e5 --out "$DIR/find_cg" --force 2>"$DIR/find.cg.log" >/dev/null
  printf "instructions: %s\n" "$(awk '/refs:/ {print $NF}' "$DIR/find.cg.log")"
fi

# growth rate of the tip envelope of a history over [t0, t1]: half the range of tip y in
# 2-s windows, least-squares slope of its log against the windows' centres
growth() {
  awk -F'\t' -v t0="$2" -v t1="$3" '!/^#/ && $1 >= t0 && $1 < t1 {
      w = int(($1 - t0) / 2); if (!(w in mx) || $3 > mx[w]) mx[w] = $3; if (!(w in mn) || $3 < mn[w]) mn[w] = $3 }
    END { n = 0; for (w in mx) { x = t0 + 2 * w + 1; y = log((mx[w] - mn[w]) / 2); n++; sx += x; sy += y; sxx += x * x; sxy += x * y }
      printf "%.6f\n", (n * sxy - sx * sy) / (n * sxx - sx * sx) }' "$1"
}

echo "== 2. a time-run bracket: bisection with lcebeam run (t_end = 40 s), from [500, 1000]"
lo=500; hi=1000; total=0; k=0
while awk -v a=$lo -v b=$hi 'BEGIN {exit !((b - a) > 0.01 * (a + b) / 2)}'; do
  k=$((k + 1))
  mid=$(awk -v a=$lo -v b=$hi 'BEGIN {printf "%.6f", (a + b) / 2}')
  /usr/bin/time -f "USER %U %S" -o "$DIR/run$k.time" "$BIN" run data/oscill.scene $S --set J=$mid \
    --set t_end=40 --set dt_shape=0 --out "$DIR/run$k" --force 2>/dev/null
  g=$(growth "$DIR/run$k/history.tsv" 16 40)
  c=$(ucpu "$DIR/run$k.time")
  total=$(awk -v a=$total -v b=$c 'BEGIN {print a + b}')
  printf "run %d: J = %.4f: envelope growth %+.5f 1/s (CPU %.2f s)\n" $k "$mid" "$g" "$c"
  if awk -v g=$g 'BEGIN {exit !(g > 0)}'; then hi=$mid; above=$DIR/run$k; else lo=$mid; fi
done
awk -v a=$lo -v b=$hi -v j=$Jc -v t=$total -v k=$k 'BEGIN {m = (a + b) / 2;
  printf "bracket [%.4f, %.4f] (%.2f %% of its midpoint %.4f); J_c of the analysis inside: %s, %.3f %% from the midpoint; %d runs, CPU %.1f s\n",
    a, b, 100 * (b - a) / m, m, (j >= a && j <= b) ? "yes" : "NO", 100 * (j - m) / m, k, t }'

echo "== 3. onset frequency: the run just above the threshold, its last 20 s"
if [ -n "${above:-}" ]; then
  awk -F'\t' -v fc="$fc" '!/^#/ && $1 >= 20 {n++; t[n] = $1; y[n] = $3; s += $3} END { m = s / n; c = 0;
    for (i = 2; i <= n; i++) if (y[i-1] < m && y[i] >= m) { tc = t[i-1] + (m - y[i-1]) * (t[i] - t[i-1]) / (y[i] - y[i-1]);
      if (!c) t0 = tc; t1 = tc; c++ }
    f = (c - 1) / (t1 - t0); printf "run %.6f Hz, analysis %.6f Hz: %.2e relative\n", f, fc, f / fc - 1 }' "$above/history.tsv"
fi

echo "== 4. the threshold on refined discretizations (lcebeam stability --find J=700:800 --points 3)"
for d in "n_s=16 n_z=8" "n_s=16 n_z=16" "n_s=32 n_z=8" "n_s=32 n_z=16" "n_s=64 n_z=8" \
         "n_s=16 mesh_grade=1" "n_s=32 mesh_grade=1" "n_s=64 mesh_grade=1"; do
  sets=$(for kv in $d; do printf -- "--set %s " "$kv"; done)
  "$BIN" stability data/oscill.scene $S $sets --find J=700:800 --points 3 --out "$DIR/mesh" --force 2>/dev/null
  printf "%-22s J_c = %.4f W/m^2, onset %.5f Hz\n" "$d" \
    "$(awk -F'\t' '$1=="critical_J_fine" {print $2}' "$DIR/mesh/summary.tsv")" \
    "$(awk -F'\t' '$1=="critical_freq_Hz_fine" {print $2}' "$DIR/mesh/summary.tsv")"
done
