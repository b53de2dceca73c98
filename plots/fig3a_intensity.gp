# Fig. 3a: stress for two intensities (water).
load "plots/common.gp"
set output "plots/fig3a_intensity.png"
set title "photostress: intensity (water)"
set xlabel "t [s]"; set ylabel "stress [kPa]"; set key bottom right
plot "out/photostress/history.tsv" u 1:($4/1e3) w l lw 1.5 t "J = 400 W/m^2 (40 mW/cm^2)", \
     "out/photostress_J1000/history.tsv" u 1:($4/1e3) w l lw 1.5 t "J = 1000 W/m^2 (100 mW/cm^2)"
