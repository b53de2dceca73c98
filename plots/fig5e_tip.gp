# Fig. 5e: vertical displacement of the tip.
load "plots/common.gp"
set output "plots/fig5e_tip.png"
set title "oscill: tip vertical displacement"
set xlabel "t [s]"; set ylabel "tip y [mm]"; unset key
plot "out/oscill/history.tsv" u 1:($3*1e3) w l lw 1
