#!/bin/sh
# Run the scenes and variants whose output is missing, then render every figure.
# usage: plots/make_plots.sh BIN      (from the project root; `make plots` does this)
set -e
bin=${1:-bin/lcebeam}
run() { # name scene args...
  name=$1; scene=$2; shift 2
  [ -f out/$name/history.tsv ] || "$bin" run data/$scene.scene --out out/$name "$@"
}
run photostress photostress
run photostress_J1000 photostress --set J=1000
run photostress_air photostress --set h_c=5
run bend bend
run bend_chemical bend --set effects=chemical
run bend_thermal bend --set effects=thermal
run bend_cn bend --set heat_model=cn
run oscill oscill
for g in plots/fig*.gp; do gnuplot "$g"; done
./plots/headline.sh
ls plots/*.png
