# Fig. 3b: stress in water and in air.
load "plots/common.gp"
set output "plots/fig3b_environment.png"
set title "photostress: environment (J = 400 W/m^2)"
set xlabel "t [s]"; set ylabel "stress [kPa]"; set key bottom right
plot "out/photostress/history.tsv" u 1:($4/1e3) w l lw 1.5 t "water, h_c = 25 W/(m^2 K)", \
     "out/photostress_air/history.tsv" u 1:($4/1e3) w l lw 1.5 t "air, h_c = 5 W/(m^2 K)"
