# Fig. 4d: cis fraction through the thickness at S = 0.1 L.
load "plots/common.gp"
set output "plots/fig4d_nc_profile.png"
set title "bend: n_c(z) at S = 0.1 L"
set xlabel "n_c [-]"; set ylabel "z [um]"; set key outside right
plot for [k in "1 3 5 10 20 30"] "out/bend/profiles.tsv" u (abs($1-k)<1e-9 ? $3 : 1/0):($2*1e6) w lp lw 2 t "t = ".k." s"
