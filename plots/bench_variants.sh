#!/bin/sh
# bench_variants.sh -- issue 11's variants against their own full-model references
# (make bench-variants).
#
# Each variant is the shipped scene with one key changed (--set), run as a user would:
# the discretization and the shortcuts are the program's own choice (whatever the code
# does for that variant today; n_s, n_z, steps and the shortcuts taken are columns).  Its
# reference is the same variant in the full model (plots/bench_lib.sh: heat_model = cn,
# rod_solver = newton, decay = on, refined in every parameter; the reference's own error
# |REF - REF_HALF|/3), computed once and cached in out/bench_ref/ (plots/bench_lib.sh
# refkey: the physical parameters the reference runs with and the reference settings).
# The same variant is also run with the other decay setting, and decay = off's own
# error is the decay = off run against the decay = on run (same discretization): the
# error of the shortcut where the scene takes it (oscill), and of the paper's neglect
# the scene does not take (bend, photostress: they ship decay = on).
# `oscill|J=1e4` is the oscill scene itself (its default J), listed with its three variants.
# Targets (issue 11): bend max tip error over the 30 s <= 1e-4 L; photostress history
# <= 1e-3 of saturation; oscill frequency <= 1e-3, amplitude <= 1 %.
# Writes data/bench_variants.tsv and data/bench_variants.md.  One run each (a wall time
# is an indication only; the machine is shared).
#
# usage: plots/bench_variants.sh BIN [SCENE...]   (from the project root)
set -eu
BIN=${1:-bin/lcebeam}
[ $# -gt 0 ] && shift
ONLY="$*"
OUT=out/bench_variants
mkdir -p $OUT data
export OPENBLAS_NUM_THREADS=1
. plots/bench_lib.sh
start=$(date +%s)
load0=$(cut -d' ' -f1-3 /proc/loadavg)

variants() { cat <<'EOF2'
bend|effects=both
bend|effects=chemical
bend|effects=thermal
bend|h=5e-6
bend|h=20e-6
bend|h=50e-6
bend|h=200e-6
bend|J=40
bend|J=4000
bend|alpha=0.3
bend|alpha=3.141592653589793
bend|gravity=9.81
bend|inertia=on
photostress|J=400
photostress|J=1000
photostress|h_c=5
photostress|h_c=25
photostress|decay=on
oscill|J=1e4
oscill|J=5e3
oscill|J=2e4
oscill|alpha=1.2
EOF2
}

TSV=data/bench_variants.tsv
echo "# $(date -u +%Y-%m-%dT%H:%MZ), $(git describe --always --dirty 2>/dev/null || echo unknown); errors against each variant's full-model reference (e1 e2 e3 as in data/bench.tsv), the variant as the program runs it; dof = decay = off's own error (the variant with decay = off against it with decay = on)" > $TSV
echo "# scene	variant	shortcuts	n_s	n_z	steps	wall_s	e1	e2	e3	verdict	decay	dof_e1	dof_e2	dof_e3	dof_verdict	ref_e1	ref_e2	ref_e3	warnings" >> $TSV
i=0
variants | while IFS='|' read scene var; do
  case " $ONLY " in "  ") ;; *" $scene "*) ;; *) continue ;; esac
  i=$((i + 1))
  echo "bench-variants: $scene $var" >&2
  k=$(kind $scene)
  if ! c=$(refdir $scene $var); then
    printf '%s\t%s\treference failed\n' $scene "$var" >> $TSV; continue
  fi
  d=$OUT/v$i; dd=$OUT/v${i}_decay
  if r=$(run_once $scene $d $var); then
    # shellcheck disable=SC2086
    set -- $r; e=$(errors $k $d $c/ref)
  else
    set -- nan nan failed; e="nan nan nan"
  fi
  wall=$1; steps=$3
  # inertia = on: tol's choice (bend: 290 elements, 3.5e-5 s) is finer than the dynamic
  # reference (96, 1.25e-4 s: plots/bench_lib.sh), against which the row measured the
  # reference's error (1.6e-4 L, FAIL).  A reference finer than the choice would cost
  # ~2x the run (1276 s at 1.5x, docs/bench.md); instead Richardson on the run itself:
  # the same variant at half the resolution (n_s/2, twice the step ceiling: a quarter of
  # the run's cost; the phase drift, which dominates, is second order in both), and the
  # run's error taken as |run - half|/3.  The full-model reference's error stays in the
  # ref_ columns.
  rich=0
  if [ "$(param $scene inertia $var)" = on ] && [ "$k" = tip ] && [ -f $d/summary.tsv ]; then
    rns=$(awk -F'\t' '$1=="n_s"{print $2}' $d/summary.tsv); rdt=$(awk -F'\t' '$1=="dt"{print $2}' $d/summary.tsv)
    if awk -v n="$rns" -v t="$rdt" 'BEGIN { exit !(n > 96 || t < 1.25e-4) }'; then
      rdt2=$(awk -v t="$rdt" 'BEGIN { printf "%.6g", 2 * t }')
      # shellcheck disable=SC2086
      if run_once $scene $OUT/v${i}_half $var n_s=$(( (rns + 1) / 2 )) dt=$rdt2 > /dev/null; then
        e=$(errors $k $d $OUT/v${i}_half | awk '{ for (j = 1; j <= NF; j++) printf "%s%s", ($j == "-" || $j == "nan") ? $j : sprintf("%.6e", $j / 3), (j < NF ? " " : "\n") }')
        rich=1
      fi
    fi
  fi
  # decay = off's own error: the decay = off run against the decay = on run
  dec=$(param $scene decay $var)
  if [ "$dec" = on ]; then flip=off; else flip=on; fi
  if run_once $scene $dd $var decay=$flip > /dev/null && [ -f $d/summary.tsv ]; then
    if [ $flip = off ]; then ed=$(errors $k $dd $d); else ed=$(errors $k $d $dd); fi
  else ed="nan nan nan"; fi
  ns=$(awk -F'\t' '$1=="n_s"{print $2}' $d/summary.tsv 2>/dev/null || true)
  nz=$(awk -F'\t' '$1=="n_z"{print $2}' $d/summary.tsv 2>/dev/null || true)
  nw=$(awk -F'\t' '$1=="warnings" && $2 != "" && $2 != "none" {print $2}' $d/summary.tsv 2>/dev/null | sed 's/\t/ /g' || true)
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' $scene "$var" "$(shortcuts $d 2>/dev/null || echo -)$([ $rich = 1 ] && echo ' [e: Richardson, run vs half]')" "$ns" "$nz" "$steps" "$wall" \
    "$(echo $e | tr ' ' '\t')" "$(verdict $k "$e")" "$dec" "$(echo $ed | tr ' ' '\t')" "$(verdict $k "$ed")" \
    "$(referr $k $c | tr ' ' '\t')	${nw:--}" >> $TSV
done
took=$(( $(date +%s) - start ))
load1=$(cut -d' ' -f1-3 /proc/loadavg)
{
  echo "$(sed -n '1s/^# //p' $TSV); load average $load0 (start), $load1 (end); $took s."
  echo
  echo "| scene | variant | shortcuts taken | n_s | n_z | steps | error 1 | error 2 | error 3 | target | decay | decay = off's own error: e1 | e2 | e3 | | reference's own error | warnings |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
  awk -F'\t' '!/^#/ { v = ($11 == "FAIL") ? "**FAIL**" : $11; w = ($16 == "FAIL") ? "**FAIL**" : $16
    r = $17 " " $18 " " $19; gsub(/ -/, "", r)
    wn = ($20 == "-" || $20 == "") ? "-" : substr($20, 1, 60) "..."
    printf "| %s | `%s` | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", $1,$2,$3,$4,$5,$6,$8,$9,$10,v,$12,$13,$14,$15,w,r,wn}' $TSV
} > data/bench_variants.md
cat data/bench_variants.md
