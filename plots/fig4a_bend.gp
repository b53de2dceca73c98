# Fig. 4a: bending toward the light and back: shapes at t = 0..30 s and the tip.
load "plots/common.gp"
set output "plots/fig4a_bend.png"
set multiplot layout 1,2 title "bend: clamped-free beam, light from above (J = 400 W/m^2, air)"
set title "shapes (every 1 s)"; set xlabel "x [mm]"; set ylabel "y [mm]"; set size ratio -1
unset key; set cbrange [0:30]; set cblabel "t [s]"
plot for [k=0:30] "out/bend/shapes.tsv" u (abs($1-k)<1e-9 ? $3*1e3 : 1/0):($4*1e3):(k) w l lc palette lw 1.5
unset colorbox; set size noratio; set title "tip"; set xlabel "t [s]"; set ylabel "[mm]"; set key top right
plot "out/bend/history.tsv" u 1:($2*1e3) w l lw 2 t "tip x", "" u 1:($3*1e3) w l lw 2 t "tip y"
unset multiplot
