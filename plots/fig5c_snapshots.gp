# Fig. 5c: snapshots of the oscillating beam.
load "plots/common.gp"
set output "plots/fig5c_snapshots.png"
set title "oscill: shapes every 0.5 s"
set xlabel "x [mm]"; set ylabel "y [mm]"; set size ratio -1; unset key
set cbrange [0:10]; set cblabel "t [s]"
plot for [k=0:20] "out/oscill/shapes.tsv" u (abs($1-0.5*k)<1e-9 ? $3*1e3 : 1/0):($4*1e3):(0.5*k) w l lc palette lw 1.5
