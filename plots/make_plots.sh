#!/bin/sh
# make_plots.sh -- the paper's figures and headline numbers from fresh runs of the
# scenes as shipped (and their variants) in a build folder, never from out/ (which a
# user may have changed).  A run is redone when the program, its scene or this script
# is newer than its summary; the figures are rendered every time (same data, same
# bytes), so the committed figures and data/headline.md change only when the defaults
# (or the figure scripts) do.
# usage: plots/make_plots.sh BIN DIR      (from the project root; `make plots` does this)
# FIGURES=0: the runs and their tables only, no figure, headline or record written
# (plots/check_figures.sh, `make check-figures`).  Otherwise the tables' digests go to
# plots/figures.sha256 with the figures: the check compares a fresh set with that record
# (PNG bytes depend on gnuplot's version; the tables the figures draw do not).
set -eu
bin=${1:-bin/lcebeam}
P=${2:-build/paper}
FIGURES=${FIGURES:-1}
mkdir -p "$P"
run() { # name scene settings...
  name=$1; scene=$2; shift 2
  s=$P/$name/summary.tsv
  if [ -f "$s" ] && [ "$s" -nt "$bin" ] && [ "$s" -nt "data/$scene.scene" ] && [ "$s" -nt "$0" ]; then return 0; fi
  "$bin" run "data/$scene.scene" "$@" --out "$P/$name" --force
}
run photostress photostress
run photostress_J1000 photostress --set J=1000
run photostress_air photostress --set h_c=5
run bend bend
run bend_chemical bend --set effects=chemical
run bend_thermal bend --set effects=thermal
run bend_cn bend --set heat_model=cn
run oscill oscill
run oscill_anim oscill --set dt_shape=0.002      # shapes for the animation's last cycles
run oscill_sustained oscill_sustained           # the limit cycle, and from a second start:
run oscill_sustained_03 oscill_sustained --set tip_angle0=-0.3
./plots/sustained_cycles.sh "$P/oscill_sustained"
./plots/sustained_cycles.sh "$P/oscill_sustained_03"
[ "$FIGURES" = 0 ] && exit 0
fig() { # script run image
  gnuplot -e "run='$P/$2'; out='plots/$3'" "plots/$1.gp"
  echo "plots/$3"
}
fig stress photostress fig2c_stress.png
fig probe photostress fig2d_T_nc.png
for g in fig3a_intensity fig3b_environment fig4b_effects; do
  gnuplot -e "paper='$P'; out='plots/$g.png'" "plots/$g.gp"; echo "plots/$g.png"
done
fig shapes bend fig4a_bend.png
fig profile_T bend_cn fig4c_T_profile.png
fig profile_nc bend fig4d_nc_profile.png
fig energy oscill fig5b_energy.png
fig snapshots oscill fig5c_snapshots.png
fig deps oscill fig5d_deps.png
fig tip oscill fig5e_tip.png
for g in tip phase; do
  gnuplot -e "run='$P/oscill_sustained'; run2='$P/oscill_sustained_03'; out='plots/sustained_$g.png'" "plots/sustained_$g.gp"
  echo "plots/sustained_$g.png"
done
fig sustained_energy oscill_sustained sustained_energy.png
fig sustained_shapes oscill_sustained sustained_shapes.png
fig anim bend bend_shapes.gif
fig anim oscill_anim oscill_shapes.gif
./plots/headline.sh "$P"
./plots/check_figures.sh --digest "$P" > plots/figures.sha256
echo plots/figures.sha256
