# bench_lib.sh -- shared by plots/bench.sh and plots/bench_variants.sh (sourced, POSIX sh).
# shellcheck shell=sh
#
# The full model (the benchmark reference): every shortcut off -- heat_model = cn (no
# two-scale heat), rod_solver = newton (no closed-form rod), decay = on (the cis
# relaxation n_c/tau of eq. (2) and its heating, eq. (4): every scene has a finite tau)
# -- and every discretization parameter refined (n_s, n_z, dt, quad_s = 1 with Newton,
# rtol/atol/split_tol).  REF_HALF is the same at half the resolution; the reference's
# own error is |REF - REF_HALF| / 3 (Richardson for second order; the rod with Newton
# is second order along S, CN in time, the heat stage's n_z; the chemical moment
# converges faster in n_z, so /3 is conservative there).
#
# Needs: BIN (the program), OUT (scratch directory).

median() { sort -g | awk '{a[NR]=$1} END {if (NR%2) print a[(NR+1)/2]; else print (a[NR/2]+a[NR/2+1])/2}'; }

sets() { for kv in "$@"; do printf ' --set %s' "$kv"; done; }

# param SCENE KEY [SETTINGS...]: a key's value in force for the scene with the settings
param() {
  _sc=$1; _k=$2; shift 2
  # shellcheck disable=SC2046
  $BIN params data/$_sc.scene $(sets "$@") 2>/dev/null | awk -v k=$_k '$1==k {print $3}'
}

# ref_settings SCENE WHICH [VARIANT...]: WHICH = REF or REF_HALF; the variant decides
# statics/dynamics and the thickness (thicker beams get more layers: the bleaching front,
# width ~d, must be resolved: docs/accuracy.md's n_z table).
ref_settings() {
  _sc=$1; _w=$2; shift 2
  _in=$(param $_sc inertia "$@"); _h=$(param $_sc h "$@"); _d=$(param $_sc d "$@")
  _nz=$(awk -v h=$_h -v d=$_d 'BEGIN { print (h / d > 3) ? 64 : 32 }')
  if [ "$_in" = on ]; then
    if [ $_w = REF ]; then echo "heat_model=cn decay=on n_s=96 n_z=$((_nz / 2)) dt=1.25e-4 adapt=off split_tol=1e-9 rho_inf=1"
    else echo "heat_model=cn decay=on n_s=48 n_z=$((_nz / 4)) dt=2.5e-4 adapt=off split_tol=1e-9 rho_inf=1"; fi
  else
    case $_sc in photostress) _ns=160 ;; *) _ns=320 ;; esac
    if [ $_w = REF ]; then echo "heat_model=cn rod_solver=newton decay=on quad_s=1 n_s=$_ns n_z=$_nz dt=0.0125 rtol=1e-6 atol=1e-10 split_tol=1e-9"
    else echo "heat_model=cn rod_solver=newton decay=on quad_s=1 n_s=$((_ns / 2)) n_z=$((_nz / 2)) dt=0.025 rtol=1e-6 atol=1e-10 split_tol=1e-9"; fi
  fi
}

# shortcuts DIR: the shortcuts a run took, read from its summary.tsv ("none" if none):
# two-scale heat, closed-form rod, decay off, generalized-alpha damping (rho_inf < 1);
# no heat stage under effects = chemical is exact (T is not in eq. (1)) and not listed.
shortcuts() {
  awk -F'\t' '
    $1 == "model_heat" && $2 ~ /two-scale/ { h = "two-scale" }
    $1 == "rod_method" && $2 ~ /exact-f0/ { r = "closed-form" }
    $1 == "decay" && $2 == "off" { d = "decay-off" }
    $1 == "inertia" { dyn = ($2 == "on") }
    $1 == "rho_inf" { ri = $2 }
    END { s = ""
      if (h) s = s h ","; if (r) s = s r ","; if (d) s = s d ","
      if (dyn && ri < 1) s = s "galpha-" ri ","
      sub(/,$/, "", s); print (s == "" ? "none" : s) }' $1/summary.tsv
}

# run_once SCENE DIR SETTINGS...: one run; prints "wall_s process_s steps"; fails loudly
run_once() {
  _sc=$1; _d=$2; shift 2
  _t0=$(date +%s%N)
  # shellcheck disable=SC2046
  if ! $BIN run data/$_sc.scene $(sets "$@") --out $_d --force 2>$_d.err >/dev/null; then
    echo "bench: run failed: $_sc $* ($(tail -1 $_d.err))" >&2; return 1
  fi
  _t1=$(date +%s%N)
  _w=$(awk -F'\t' '$1=="wall_s"{print $2}' $_d/summary.tsv)
  _s=$(awk -F'\t' '$1=="steps"{print $2}' $_d/summary.tsv)
  echo "$_w $(( (_t1 - _t0) / 1000 )) $_s" | awk '{printf "%s %.6f %s\n", $1, $2 / 1e6, $3}'
}

# instructions SCENE SETTINGS...: instructions of the whole process under callgrind
instructions() {
  _sc=$1; shift
  _d=$OUT/callgrind_run
  # shellcheck disable=SC2046
  valgrind --tool=callgrind --callgrind-out-file=/dev/null $BIN run data/$_sc.scene $(sets "$@") \
    --out $_d --force 2>&1 >/dev/null | awk '/Collected :/ {print $NF}'
}

# kind SCENE: which headline errors (bend: tip; photostress: stress; oscill: frequency)
kind() { case $1 in photostress) echo stress ;; oscill*) echo osc ;; *) echo tip ;; esac; }

# errors KIND DIR REFDIR: "e1 e2 e3" --
#   tip:    |tip(3 s) - ref|/L, max over the run |tip - ref|/L, -
#   stress: rel. saturation stress, |t95 - ref| [s], max |stress - ref| / |saturation|
#   osc:    rel. frequency (upward zero crossings of tip y in the second half), rel.
#           amplitude (half peak-to-peak over the last 1 s), max envelope error per 1-s
#           window / final amplitude
# "nan" if the output times differ.
errors() {
  L=$(awk -F'\t' '$1=="L"{print $2}' $3/summary.tsv)
  paste $2/history.tsv $3/history.tsv | awk -F'\t' -v kind=$1 -v L=$L '
  /^#/ { next }
  { o = NF / 2; if ($1 != $(o + 1)) bad = 1
    n++; t[n] = $1; x[n] = $2; y[n] = $3; s[n] = $4; xr[n] = $(o + 2); yr[n] = $(o + 3); sr[n] = $(o + 4) }
  function abs(v) { return v < 0 ? -v : v }
  function freq(yy,   i, c, t0, t1, tc) {
    c = 0
    for (i = 3; i <= n; i++) if (t[i] > t[n] / 2 && yy[i - 1] < 0 && yy[i] >= 0) {
      tc = t[i - 1] - yy[i - 1] * (t[i] - t[i - 1]) / (yy[i] - yy[i - 1]); if (!c) t0 = tc; t1 = tc; c++ }
    return c > 1 ? (c - 1) / (t1 - t0) : 0
  }
  function amp(yy,   i, mx, mn) {
    mx = -1e300; mn = 1e300
    for (i = 1; i <= n; i++) if (t[i] >= t[n] - 1) { if (yy[i] > mx) mx = yy[i]; if (yy[i] < mn) mn = yy[i] }
    return (mx - mn) / 2
  }
  function t95(ss,   i, a) {
    for (i = 2; i <= n; i++) if (ss[i] >= 0.95 * ss[n]) { a = i; break }
    if (!a) return 0
    return t[a - 1] + (0.95 * ss[n] - ss[a - 1]) * (t[a] - t[a - 1]) / (ss[a] - ss[a - 1])
  }
  END {
    if (bad || n == 0) { print "nan nan nan"; exit }
    if (kind == "tip") {
      m = 0; e3 = 0
      for (i = 1; i <= n; i++) { d = sqrt((x[i] - xr[i]) ^ 2 + (y[i] - yr[i]) ^ 2) / L; if (d > m) m = d; if (t[i] == 3) e3 = d }
      printf "%.3e %.3e -\n", e3, m
    } else if (kind == "stress") {
      m = 0; sat = abs(sr[n])
      for (i = 1; i <= n; i++) { d = abs(s[i] - sr[i]) / sat; if (d > m) m = d }
      printf "%.3e %.3e %.3e\n", abs(s[n] - sr[n]) / sat, abs(t95(s) - t95(sr)), m
    } else {
      f = freq(y); fr = freq(yr); a = amp(y); ar = amp(yr)
      for (i = 1; i <= n; i++) { w = int(t[i]); if (y[i] > mx[w]) mx[w] = y[i]; if (yr[i] > mr[w]) mr[w] = yr[i]; W = w }
      m = 0; for (w = 0; w < W; w++) { d = abs(mx[w] - mr[w]) / mr[W - 1]; if (d > m) m = d }
      printf "%.3e %.3e %.3e\n", (fr ? abs(f - fr) / fr : 1), abs(a - ar) / ar, m
    }
  }'
}

# The targets (issue 11): the headline error a row is judged by and its bound.
#   tip: e2 (max over the run) <= 1e-4 L; stress: e3 (history) <= 1e-3 of saturation;
#   osc: e1 (frequency) <= 1e-3 and e2 (amplitude) <= 1e-2.
# verdict KIND "e1 e2 e3": "ok" or "FAIL"
verdict() {
  echo "$2" | awk -v k=$1 '{ bad = 0
    if ($1 == "nan") bad = 1
    else if (k == "tip" && $2 > 1e-4) bad = 1
    else if (k == "stress" && $3 > 1e-3) bad = 1
    else if (k == "osc" && ($1 > 1e-3 || $2 > 1e-2)) bad = 1
    print bad ? "FAIL" : "ok" }'
}

# refkey SCENE VARIANT...: the cache key of a variant's reference pair: the physical
# parameters the reference runs with (the key lines of `lcebeam params` down to n_s, and
# mesh_grade, with the variant and the reference settings applied: a key the reference
# sets itself, such as decay, does not enter from the scene file) and the reference
# settings (every other discretization key is explicit, so neither the program's own
# choices nor a scene file's discretization lines enter).
refkey() {
  _sc=$1; shift
  _r=$(ref_settings $_sc REF "$@"); _hf=$(ref_settings $_sc REF_HALF "$@")
  # shellcheck disable=SC2046,SC2086
  _phys=$($BIN params data/$_sc.scene $(sets "$@" $_r) 2>/dev/null | awk '$2 != "=" {next} $1 == "n_s" {d = 1} !d || $1 == "mesh_grade"')
  printf '%s|%s|%s' "$_phys" "$_r" "$_hf" | cksum | awk '{print $1}'
}

# refdir SCENE VARIANT...: the cached full-model reference pair of a variant (key:
# refkey): computes REF and REF_HALF once, prints the directory holding ref/ and half/.
# BENCH_REF_FRESH=1 recomputes (after a change of the physics in src/).
refdir() {
  _sc=$1; shift
  _r=$(ref_settings $_sc REF "$@"); _hf=$(ref_settings $_sc REF_HALF "$@")
  _c=out/bench_ref/${_sc}_$(refkey $_sc "$@")
  [ "${BENCH_REF_FRESH:-0}" = 1 ] && [ ! -f $_c/.fresh.$$ ] && rm -rf $_c && mkdir -p $_c && : > $_c/.fresh.$$
  mkdir -p $_c
  # shellcheck disable=SC2086
  if [ ! -f $_c/ref/history.tsv ]; then echo "bench: reference $_sc $* ($_r)" >&2; run_once $_sc $_c/ref "$@" $_r > $_c/ref.time; fi
  # shellcheck disable=SC2086
  if [ ! -f $_c/half/history.tsv ]; then run_once $_sc $_c/half "$@" $_hf > $_c/half.time; fi
  echo $_c
}

# referr KIND CACHEDIR: the reference's own error estimate, "e1 e2 e3" (/3)
referr() {
  errors $1 $2/half $2/ref | awk '{ for (i = 1; i <= NF; i++) printf "%s%s", ($i == "-" || $i == "nan") ? $i : sprintf("%.2e", $i / 3), (i < NF ? " " : "\n") }'
}
