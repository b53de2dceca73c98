# cycle_branch.gp -- the bifurcation diagram of `lcebeam cycle --continue` (plot_run.sh):
# the tip amplitude of the cycles against the key, stable solid, unstable dashed,
# undetermined stability as points; the Hopf point of `stability` at amplitude 0.
# gnuplot -e "run='DIR'; out='PNG'; footer='...'; key='J'; hopf=2726.9" plots/cycle_branch.gp
set terminal pngcairo size 900,600 enhanced font ",11"
set output out
set datafile commentschars "#"
set datafile separator "\t"
set xlabel key
set ylabel "tip amplitude (max - min)/2 [mm]"
set title "cycles along ".key
set label 1 footer at screen 0.01, screen 0.015 font ",8"
set key top left
set grid
st(s, v) = (s == 1 ? v : NaN)
un(s, v) = (s == 0 ? v : NaN)
ud(s, v) = (s < 0 ? v : NaN)
plot run.'/cycle.tsv' using 1:(st($13, 1e3*$4)) with linespoints lw 2 pt 7 lc rgb "#1f4e9c" title "stable", \
     '' using 1:(un($13, 1e3*$4)) with linespoints lw 2 dt 2 pt 6 lc rgb "#c0392b" title "unstable", \
     '' using 1:(ud($13, 1e3*$4)) with points pt 4 lc rgb "#777777" title "stability undetermined", \
     (hopf == hopf ? '+' : NaN) using (hopf):(0) every ::0::0 with points pt 9 ps 2 lc rgb "black" title "Hopf point (stability)"
