# Fig. 2c: photo stress in the double-clamped beam (water, 40 mW/cm^2, pulsed).
load "plots/common.gp"
set output "plots/fig2c_stress.png"
set title "photostress: stress at the clamp (J = 400 W/m^2, water)"
set xlabel "t [s]"; set ylabel "stress f_x/A [kPa]"
plot "out/photostress/history.tsv" u 1:($4/1e3) w l lw 1.5 t "stress"
