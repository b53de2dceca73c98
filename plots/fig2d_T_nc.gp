# Fig. 2d: temperature and cis fraction at S = 0.5 L over time.
load "plots/common.gp"
set output "plots/fig2d_T_nc.png"
set title "photostress: T and n_c at S = 0.5 L (thickness averages)"
set xlabel "t [s]"; set ylabel "T - T_{env} [K]"; set y2label "n_c [-]"
set y2tics; set ytics nomirror; set key top right
plot "out/photostress/history.tsv" u 1:($12-296) w l lw 1.5 t "T - T_{env}", \
     "" u 1:11 axes x1y2 w l lw 2 t "n_c"
