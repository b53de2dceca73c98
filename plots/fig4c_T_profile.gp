# Fig. 4c: temperature through the thickness at S = 0.1 L.
load "plots/common.gp"
set output "plots/fig4c_T_profile.png"
set title "bend: T(z) at S = 0.1 L"
set xlabel "T - T_{env} [K]"; set ylabel "z [um]"; set key outside right
plot for [k in "1 3 5 10 20 30"] "out/bend/profiles.tsv" u (abs($1-k)<1e-9 ? $4-296 : 1/0):($2*1e6) w lp lw 2 t "t = ".k." s"
