#!/bin/sh
# bench_scipy.sh BIN PYTHON -- the bend scene solved independently with SciPy
# (plots/scipy_bend.py: Chebyshev collocation, Radau) against lcebeam's full-model
# reference, and the speed of the two measured side by side; writes data/bench_scipy.md
# (docs/bench.md, docs/validation.md).  Not part of make test; ~1-2 min.
#   1. the SciPy solution converged: a base run and the same with S, z and rtol each
#      refined (its own error), each against the full-model reference REF (the bench's,
#      cached in out/bench_ref/) and against REF's Richardson value REF + (REF - REF_HALF)/3;
#   2. each pair "SciPy setting | lcebeam settings" (SciPy's coarsest at the error, the
#      lcebeam rung at the same or a smaller error): errors against REF, then BENCH_REPS
#      (7) interleaved runs (SciPy, lcebeam, SciPy, ...) with one thread; the times are
#      the solve_ivp call alone and lcebeam's wall_s (the time loop), medians, and their
#      ratio; the load average before and after (the machine is shared);
#   3. for the first pair, instructions under callgrind (repeatable, unlike wall times on a
#      shared machine): SciPy's solve as the whole process minus the same process stopped
#      before the solve (--setup-only), lcebeam's as lce_split_step inclusive (the steps,
#      without the history rows that wall_s excludes too); BENCH_CALLGRIND=0 skips it.
set -e
BIN=${1:-bin/lcebeam}
PY=${2:-/usr/bin/python3}
REPS=${BENCH_REPS:-7}
OUT=out/bench_scipy
OUTMD=${BENCH_SCIPY_MD:-data/bench_scipy.md}
export OPENBLAS_NUM_THREADS=1
mkdir -p $OUT
. plots/bench_lib.sh
"$PY" -c 'import numpy, scipy' 2>/dev/null || { echo "bench_scipy: $PY lacks numpy/scipy: make deps-bench" >&2; exit 1; }

# base "ns nz rtol atol", then the refinements (one knob each)
BASE="8 8 1e-7 1e-10"
REFINED="12_8_1e-7_1e-10 8_10_1e-7_1e-10 8_8_1e-8_1e-11"
# pairs: SciPy "ns nz rtol atol" | lcebeam --set list
PAIRS="5_4_3e-4_1e-6|n_s=3,n_z=4 6_5_3e-5_1e-8|n_s=6,n_z=8,dt=0.025"

load() { cut -d' ' -f1-3 /proc/loadavg; }
t_start=$(date +%s); load0=$(load)
c=$(refdir bend)
REF=$c/ref/history.tsv; HALF=$c/half/history.tsv

# scipy NAME "ns nz rtol atol" [--ref ...]: one run, its printed lines on one line
scipy() {
  _n=$1
  # shellcheck disable=SC2046
  set -- $(echo "$2" | tr _ ' ') "$3" "$4"
  # shellcheck disable=SC2086
  "$PY" plots/scipy_bend.py --bin $BIN --ns $1 --nz $2 --rtol $3 --atol $4 \
    --out $OUT/$_n.tsv ${5:+--ref $5} ${6:+--ref-half $6} | tr '\n' ' '
}
mm() { sort -g "$1" | awk 'NR == 1 {a = $1} {b = $1} END {printf "%.4g-%.4g", a, b}'; }
field() { echo "$1" | awk -v k="$2" '{ for (i = 1; i < NF; i++) if ($i == k) { print $(i + 1); exit } }'; }

{
  echo "Machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores, $(uname -sr); $("$PY" -c 'import numpy, scipy, sys; print("Python %s, NumPy %s, SciPy %s" % (sys.version.split()[0], numpy.__version__, scipy.__version__))'); OPENBLAS_NUM_THREADS=1."
  echo "Full-model reference REF: \`$(ref_settings bend REF)\` (REF_HALF: \`$(ref_settings bend REF_HALF)\`)."
  echo
  echo "**The independent solution converged** (plots/scipy_bend.py: ns, nz Chebyshev intervals along S and z; rtol, atol of Radau):"
  echo
  echo "| SciPy run | ns nz rtol atol | solve s | nfev | njev | max over 30 s \\|tip - REF\\|/L | at 3 s | against REF_HALF | against REF + (REF - REF_HALF)/3 | against the base run |"
  echo "|---|---|---|---|---|---|---|---|---|---|"
  b=$(scipy base "$(echo $BASE | tr ' ' _)" $REF $HALF)
  echo "| base | $BASE | $(field "$b" solve_s) | $(field "$b" nfev) | $(field "$b" njev) | $(field "$b" max_err_L) | $(field "$b" err3_L) | $(field "$b" half_max_err_L) | $(field "$b" richardson_max_err_L) | - |"
  for r in $REFINED; do
    o=$(scipy ref_$r $r $OUT/base.tsv)
    echo "| refined | $(echo $r | tr _ ' ') | $(field "$o" solve_s) | $(field "$o" nfev) | $(field "$o" njev) | | | | | $(field "$o" max_err_L) |"
  done
  echo
  echo "REF - REF_HALF: $(errors tip $c/half $c/ref | awk '{print "max " $2 " L, at 3 s " $1 " L"}')."
  echo
  echo "**Side by side** ($REPS interleaved runs each, SciPy then lcebeam; solve_ivp alone / lcebeam's wall_s, the time loop; medians):"
  echo
  echo "| SciPy setting (ns nz rtol atol) | its max error vs REF | nfev njev nlu | lcebeam settings | its max error vs REF | steps | SciPy solve median s | lcebeam solve median s | ratio | SciPy min-max s | lcebeam min-max s |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|"
  for pr in $PAIRS; do
    sp=${pr%%|*}; ls=$(echo ${pr#*|} | tr , ' ')
    e=$(scipy pair_$sp $sp $REF)
    # shellcheck disable=SC2086
    st=$(run_once bend $OUT/lce $ls | awk '{print $3}')
    el=$(errors tip $OUT/lce $c/ref | awk '{print $2}')
    : > $OUT/ts; : > $OUT/tl
    i=0
    while [ $i -lt $REPS ]; do
      field "$(scipy pair_$sp $sp)" solve_s >> $OUT/ts
      # shellcheck disable=SC2086
      run_once bend $OUT/lce $ls | awk '{print $1}' >> $OUT/tl
      i=$((i + 1))
    done
    ms=$(median < $OUT/ts | awk '{printf "%.4g", $1}'); ml=$(median < $OUT/tl | awk '{printf "%.4g", $1}')
    echo "| \`$(echo $sp | tr _ ' ')\` | $(field "$e" max_err_L) | $(field "$e" nfev) $(field "$e" njev) $(field "$e" nlu) | \`$ls\` | $el | $st | $ms | $ml | $(awk -v a=$ms -v b=$ml 'BEGIN { printf "%.3g", a / b }') | $(mm $OUT/ts) | $(mm $OUT/tl) |"
  done
  if [ "${BENCH_CALLGRIND:-1}" = 1 ]; then
    sp=${PAIRS%%|*}; ls=$(echo "${PAIRS%% *}" | sed 's/.*|//' | tr , ' ')
    # shellcheck disable=SC2046
    set -- $(echo "$sp" | tr _ ' ')
    cg() { valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" 2>&1 >/dev/null | awk '/Collected :/ {print $NF}'; }
    pa=$(cg "$PY" plots/scipy_bend.py --bin $BIN --ns $1 --nz $2 --rtol $3 --atol $4)
    pb=$(cg "$PY" plots/scipy_bend.py --bin $BIN --ns $1 --nz $2 --rtol $3 --atol $4 --setup-only)
    # shellcheck disable=SC2046
    li=$(cg --toggle-collect=lce_split_step $BIN run data/bend.scene $(sets $ls) --out $OUT/lce --force)
    echo
    echo "Instructions (callgrind) of the first pair's solves: SciPy $(awk -v a=$pa -v b=$pb 'BEGIN { printf "%.1f M (%.1f M whole process - %.1f M stopped before the solve)", (a - b) / 1e6, a / 1e6, b / 1e6 }'), lcebeam $(awk -v a=$li 'BEGIN { printf "%.1f M", a / 1e6 }') (lce_split_step): ratio $(awk -v a=$pa -v b=$pb -v c=$li 'BEGIN { printf "%.2g", (a - b) / c }')."
  fi
  echo
  echo "Load average $load0 (start), $(load) (end); $(( $(date +%s) - t_start )) s."
} > $OUT/bench_scipy.md
mv $OUT/bench_scipy.md $OUTMD
cat $OUTMD
