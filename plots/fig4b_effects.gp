# Fig. 4b: shape at t = 3 s with both, chemical and thermal strain.
load "plots/common.gp"
set output "plots/fig4b_effects.png"
set title "bend: shape at t = 3 s by effect"
set xlabel "x [mm]"; set ylabel "y [mm]"; set size ratio -1; set key top left
sel(f) = sprintf("< awk -F'\\t' '$1==3' %s", f)
plot sel("out/bend/shapes.tsv") u ($3*1e3):($4*1e3) w l lw 3 t "both", \
     sel("out/bend_chemical/shapes.tsv") u ($3*1e3):($4*1e3) w l lw 2 dt 2 t "chemical", \
     sel("out/bend_thermal/shapes.tsv") u ($3*1e3):($4*1e3) w l lw 2 t "thermal"
