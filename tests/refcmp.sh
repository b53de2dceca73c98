#!/bin/sh
# refcmp.sh -- the error of one run of a scene variant against the full model refined in
# every parameter (a developer tool; docs/accuracy.md says how to read it).
#
# usage: tests/refcmp.sh [-b BIN] [-q] SCENE [KEY=VALUE]... [-- KEY=VALUE...]
#   KEY=VALUE before `--`: the variant (applied to the run and to the reference);
#   after `--`: the run's own settings (discretization, heat_model, ...), applied to the
#   run only.  -q: print only the summary line.  BIN defaults to bin/lcebeam.
#
# The reference is the variant with every shortcut off and every discretization
# parameter refined: heat_model = cn, quad_s = 1 with rod_solver = newton (Newton on the
# linear-theta rod, also where the closed form fits),
# n_s = 160, n_z = 32, dt = 0.0125, rtol = 1e-6, atol = 1e-10, split_tol = 1e-9
# (oscill: n_s = 96, n_z = 16, dt = 1.25e-4, fixed steps, rho_inf = 1: no numerical
# damping).  The scene's decay setting is kept (pass decay=on as a variant for the cis
# relaxation; the benchmark's reference, plots/bench_lib.sh, turns it on).  A second reference at half
# that resolution (n_s = 80, n_z = 16, dt = 0.025; oscill n_s = 48, n_z = 8, dt = 2.5e-4)
# estimates the reference's own error: for second-order convergence it is
# |REF - REF_HALF|/3, printed as `ref_err`.  Reference runs are cached in
# out/refcmp/<scene>_<checksum of the variant>/ (delete the directory to recompute).
#
# Printed errors (rows of history.tsv are matched by time; a run whose output times
# differ from the reference's is reported as an error):
#   bend (clamped-free, quasi-static): tip = max over the run of |tip - tip_ref|/L, its time,
#     tip3 = |tip(3 s) - tip_ref(3 s)|/L (when t = 3 s is an output time);
#   photostress: hist = max over the run of |stress - stress_ref|/|stress_ref(t_end)|,
#     sat = relative error of the last stress, t95 = error of the time the stress first
#     reaches 95 % of its last value [s];
#   oscill (inertia = on): freq, amp = relative errors of the tip-y frequency (upward zero
#     crossings in the second half) and of the half peak-to-peak over the last 1 s of t
#     (both need history rows that resolve the period: dt_out well below it), and tip as
#     for bend;
#   every scene: for each history column, the largest difference, absolute and relative
#     to the largest |value| of the reference column (`cols`, not with -q).
set -eu
BIN=bin/lcebeam
QUIET=0
while [ $# -gt 0 ]; do
  case $1 in
  -b) BIN=$2; shift 2 ;;
  -q) QUIET=1; shift ;;
  -h|--help) sed -n '2,30p' "$0"; exit 0 ;;
  *) break ;;
  esac
done
[ $# -ge 1 ] || { echo "usage: $0 [-b BIN] [-q] SCENE [KEY=VALUE]... [-- KEY=VALUE...]" >&2; exit 2; }
SCENE=$1; shift
FILE=data/$SCENE.scene
[ -f "$FILE" ] || { echo "refcmp: no scene file $FILE" >&2; exit 2; }
[ -x "$BIN" ] || { echo "refcmp: no program $BIN (make first)" >&2; exit 2; }
VAR=""; OWN=""; own=0
for a in "$@"; do
  if [ "$a" = "--" ]; then own=1; continue; fi
  case $a in *=*) ;; *) echo "refcmp: not KEY=VALUE: $a" >&2; exit 2 ;; esac
  if [ $own = 1 ]; then OWN="$OWN $a"; else VAR="$VAR $a"; fi
done
sets() { for kv in "$@"; do printf ' --set %s' "$kv"; done; }
inertia=$($BIN params "$FILE" $(sets $VAR) | awk '$1=="inertia"{print $3}')
bc=$($BIN params "$FILE" $(sets $VAR) | awk '$1=="bc"{print $3}')
L=$($BIN params "$FILE" $(sets $VAR) | awk '$1=="L"{print $3}')
if [ "$inertia" = on ]; then
  REF="heat_model=cn n_s=96 n_z=16 dt=1.25e-4 adapt=off split_tol=1e-9 rho_inf=1"
  HALF="heat_model=cn n_s=48 n_z=8 dt=2.5e-4 adapt=off split_tol=1e-9 rho_inf=1"
  kind=oscill
else
  REF="heat_model=cn rod_solver=newton quad_s=1 n_s=160 n_z=32 dt=0.0125 rtol=1e-6 atol=1e-10 split_tol=1e-9"
  HALF="heat_model=cn rod_solver=newton quad_s=1 n_s=80 n_z=16 dt=0.025 rtol=1e-6 atol=1e-10 split_tol=1e-9"
  if [ "$bc" = clamped-clamped ]; then kind=stress; else kind=tip; fi
fi
key=$(printf '%s|%s|%s' "$(cat "$FILE")" "$VAR" "$REF" | cksum | awk '{print $1}')
CACHE=out/refcmp/${SCENE}_$key
mkdir -p "$CACHE"
run() { # DIR SETTINGS...
  d=$1; shift
  # shellcheck disable=SC2046
  $BIN run "$FILE" $(sets "$@") --out "$d" --force 2>"$d.err" >/dev/null || {
    echo "refcmp: run failed ($d): $(tail -1 "$d.err")" >&2; exit 3; }
}
if [ ! -f "$CACHE/ref/history.tsv" ]; then mkdir -p "$CACHE/ref"; run "$CACHE/ref" $VAR $REF; fi
if [ ! -f "$CACHE/half/history.tsv" ]; then mkdir -p "$CACHE/half"; run "$CACHE/half" $VAR $HALF; fi
RUN=$(mktemp -d /tmp/refcmp.XXXXXX)
trap 'rm -rf "$RUN" "$RUN.err"' EXIT
run "$RUN" $VAR $OWN

# errors DIR REFDIR -> one line "name value ..." for the scene kind
errors() {
  paste "$1/history.tsv" "$2/history.tsv" | awk -F'\t' -v kind=$kind -v L="$L" '
  NR == 1 { nc = NF / 2; for (i = 1; i <= nc; i++) { name[i] = $i; sub(/^# /, "", name[i]) }; next }
  /^# / { next }   # the "# run_id" line
  {
    if ($1 != $(nc + 1)) { bad = 1 }
    n++; t[n] = $1
    for (i = 1; i <= nc; i++) {
      a = $i; b = $(i + nc)
      if (a == "nan" && b == "nan") continue
      d = a - b; if (d < 0) d = -d
      if (a == "nan" || b == "nan") d = 1e300
      if (d > dmax[i]) dmax[i] = d
      if (b < 0) b = -b
      if (b > rmax[i]) rmax[i] = b
    }
    x[n] = $2; y[n] = $3; s[n] = $4; xr[n] = $(2 + nc); yr[n] = $(3 + nc); sr[n] = $(4 + nc)
  }
  function crossing_freq(yy, m,   i, c, t0, t1, tc) {
    c = 0
    for (i = 3; i <= m; i++) if (t[i] > t[m] / 2 && yy[i - 1] < 0 && yy[i] >= 0) {
      tc = t[i - 1] - yy[i - 1] * (t[i] - t[i - 1]) / (yy[i] - yy[i - 1])
      if (!c) t0 = tc; t1 = tc; c++ }
    return c > 1 ? (c - 1) / (t1 - t0) : 0
  }
  function amp(yy, m,   i, mx, mn) {
    mx = -1e300; mn = 1e300
    for (i = 1; i <= m; i++) if (t[i] >= t[m] - 1) { if (yy[i] > mx) mx = yy[i]; if (yy[i] < mn) mn = yy[i] }
    return (mx - mn) / 2
  }
  function t95(ss, m,   i, a) {
    for (i = 2; i <= m; i++) if (ss[i] >= 0.95 * ss[m]) { a = i; break }
    if (!a || a < 2) return 0
    return t[a - 1] + (0.95 * ss[m] - ss[a - 1]) * (t[a] - t[a - 1]) / (ss[a] - ss[a - 1])
  }
  function abs(v) { return v < 0 ? -v : v }
  END {
    if (bad) { print "ERROR output times differ from the reference"; exit 1 }
    if (kind == "tip") {
      m = 0; tm = 0; e3 = "-"
      for (i = 1; i <= n; i++) {
        d = sqrt((x[i] - xr[i]) ^ 2 + (y[i] - yr[i]) ^ 2) / L
        if (d > m) { m = d; tm = t[i] }
        if (t[i] == 3) e3 = sprintf("%.3e", d)
      }
      printf "tip %.3e at_t %g tip3 %s", m, tm, e3
    } else if (kind == "stress") {
      m = 0; sat = sr[n]
      for (i = 1; i <= n; i++) { d = abs(s[i] - sr[i]) / abs(sat); if (d > m) { m = d; tm = t[i] } }
      printf "hist %.3e at_t %g sat %.3e t95 %.3e", m, tm, abs(s[n] - sat) / abs(sat), abs(t95(s, n) - t95(sr, n))
    } else {
      f = crossing_freq(y, n); fr = crossing_freq(yr, n)
      printf "freq %.3e amp %.3e", (fr ? abs(f - fr) / fr : 1), abs(amp(y, n) - amp(yr, n)) / amp(yr, n)
      m = 0; tm = 0
      for (i = 1; i <= n; i++) { d = sqrt((x[i] - xr[i]) ^ 2 + (y[i] - yr[i]) ^ 2) / L; if (d > m) { m = d; tm = t[i] } }
      printf " tip %.3e at_t %g", m, tm
    }
    printf "\n"
    for (i = 2; i <= nc; i++)
      printf "col %s %.3e %.3e\n", name[i], dmax[i], (rmax[i] > 0 ? dmax[i] / rmax[i] : 0)
  }'
}

out=$(errors "$RUN" "$CACHE/ref")
refe=$(errors "$CACHE/half" "$CACHE/ref" | head -1 | awk '{for (i = 2; i <= NF; i += 2) if ($i ~ /^[0-9.e+-]+$/ && $(i-1) != "at_t") $i = sprintf("%.2e", $i / 3); print}')
own_s=$(printf '%s' "$OWN" | sed 's/^ //')
var_s=$(printf '%s' "$VAR" | sed 's/^ //')
printf '%s [%s] run [%s]: %s | ref_err %s\n' "$SCENE" "$var_s" "$own_s" "$(echo "$out" | head -1)" "$refe"
if [ $QUIET = 0 ]; then
  grep -E '^(model_heat|rod_method|steps|rejected_steps|warnings)\b' "$RUN/summary.tsv" | tr '\t' ' ' | sed 's/^/  run: /'
  echo "$out" | awk '$1 == "col" && $3 > 0 {printf "  %-14s max |diff| %.3e  (%.3e of max |ref|)\n", $2, $3, $4}'
fi
