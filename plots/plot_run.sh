#!/bin/sh
# plot_run.sh -- the figures that fit one run folder, written into it (make plot RUN=DIR).
# The summary says the scene kind: quasi-static clamped-clamped (stress at the clamp,
# temperature and n_c at the probe), quasi-static clamped-free (shapes and tip, n_c(z)
# and T(z) at the probe, an animation of the shapes), dynamic (tip, energy, photo-strain
# difference with a zoom on the last cycles, snapshots, an animation).  Titles and
# legends come from the run's own parameters; each figure names the run id at the
# bottom.  A complete run is plotted from its complete files, an interrupted one from
# its partial files; a folder whose tables and summary name different runs is refused.
# A sweep's folder (sweep.spec and sweep.tsv, docs/sweep.md) over J and alpha gets its
# onset map (plots/onset_map.gp) instead: DIR/onset_map.png.
# usage: plots/plot_run.sh DIR      (from the project root)
set -eu
dir=${1%/}
say() { echo "plot_run: $*" >&2; }
[ -d "$dir" ] || { say "$dir: no such folder"; exit 2; }
if [ -f "$dir/sweep.spec" ]; then
  [ -f "$dir/sweep.tsv" ] || { say "$dir: a sweep without sweep.tsv yet: run 'lcebeam collect $dir' first"; exit 2; }
  axes=$(head -n 1 "$dir/sweep.tsv" | tr '\t' '\n' | sed 's/^# //')
  for k in J alpha; do
    printf '%s\n' "$axes" | grep -qx "$k" || {
      say "$dir: a sweep whose table has no column '$k': the onset map is over J and alpha (plots/onset_map.gp)"; exit 2; }
  done
  gnuplot -e "dir='$dir'" plots/onset_map.gp
  echo "$dir/onset_map.png"
  exit 0
fi
if [ -f "$dir/summary.tsv" ]; then sfx=.tsv
elif [ -f "$dir/summary.partial.tsv" ]; then sfx=.partial.tsv
else say "$dir: holds no run (no summary.tsv or summary.partial.tsv)"; exit 2; fi
summary=$dir/summary$sfx
val() { awk -F'\t' -v k="$1" '$1 == k {print $2; exit}' "$summary"; }
id=$(val run_id)
for t in history shapes profiles; do
  f=$dir/$t$sfx
  [ -f "$f" ] || continue
  tid=$(sed -n '2s/^# run_id\t//p' "$f")
  [ "$tid" = "$id" ] || { say "$f is of run '$tid', $summary of run '$id': not plotting a mixed folder"; exit 1; }
done
# a fit folder (lcebeam fit, docs/fit.md): per data column, the data against the model
# with the residuals below
if [ -f "$dir/fit_history$sfx" ]; then
  footer="run $id, $(val scene | sed 's/_/\\_/g'), fit $(val fit_status)"
  head -1 "$dir/fit_history$sfx" | tr -d '#' | tr '\t' '\n' | sed '/^ *$/d' | awk '{print NR, $1}' |
  while read -r c name; do
    case $name in t|*_model|*_resid|*_sigma) continue ;; esac
    gnuplot -e "run='$dir'; out='$dir/plot_fit_$name.png'; footer='$footer'; col='$name'; c=$c" plots/fit.gp
    echo "$dir/plot_fit_$name.png"
  done
  exit 0
fi
[ -f "$dir/history$sfx" ] || { say "$dir: no history$sfx"; exit 2; }
has() { [ -f "$dir/$1$sfx" ]; }
nshapes() { if has shapes; then awk -F'\t' '!/^#/ && $1 != last {n++; last = $1} END {print n + 0}' "$dir/shapes$sfx"; else echo 0; fi; }
footer="run $id, $(val scene | sed 's/_/\\_/g'), $(val status)"   # enhanced text: _ would subscript
# -- lcebeam cycle --continue (docs/cycle.md): the bifurcation diagram, then done --
if [ -f "$dir/cycle$sfx" ] && [ -n "$(val continue_key)" ]; then
  ck=$(val continue_key)
  hopf=$(val "hopf_$ck"); [ -n "$hopf" ] || hopf=NaN
  gnuplot -e "run='$dir'; out='$dir/plot_branch.png'; footer='$footer'; key='$ck'; hopf=$hopf" plots/cycle_branch.gp
  echo "$dir/plot_branch.png"
  exit 0
fi
[ -f "$dir/history$sfx" ] || { say "$dir: no history$sfx"; exit 2; }
fig() { # script image
  gnuplot -e "run='$dir'; out='$dir/$2'; footer='$footer'" "plots/$1.gp"
  echo "$dir/$2"
}
if [ "$(val inertia)" = on ]; then
  fig tip plot_tip.png
  fig energy plot_energy.png
  fig deps plot_deps.png
  fig probe plot_probe.png
  if has shapes; then
    fig snapshots plot_shapes.png
    if [ "$(nshapes)" -ge 20 ]; then fig anim plot_shapes.gif
    else say "$(nshapes) shapes are too few for an animation of the last cycles: run with a small dt_shape (e.g. --set dt_shape=0.002)"; fi
  fi
elif [ "$(val bc)" = clamped-clamped ]; then
  fig stress plot_stress.png
  fig probe plot_probe.png
  if has shapes; then fig snapshots plot_shapes.png; fi
else
  fig shapes plot_shapes.png
  fig probe plot_probe.png
  if has profiles; then
    fig profile_nc plot_profile_nc.png
    case "$(val model_heat)" in off*) ;; *) fig profile_T plot_profile_T.png ;; esac
  fi
  if [ "$(nshapes)" -ge 2 ]; then fig anim plot_shapes.gif; fi
fi
