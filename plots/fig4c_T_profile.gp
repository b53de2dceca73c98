# Fig. 4c: temperature through the thickness at S = 0.1 L (Crank-Nicolson in z).
load "plots/common.gp"
set output "plots/fig4c_T_profile.png"
set multiplot layout 1,2 title "bend: T(z) at S = 0.1 L (heat\\_model = cn)"
set xlabel "T - T_{env} [K]"; set ylabel "z [um]"; set key bottom right font ",9"
plot for [k in "1 3 5 10 20 30"] "out/bend_cn/profiles.tsv" u (abs($1-k)<1e-9 ? $4-296 : 1/0):($2*1e6) w lp lw 2 t "t = ".k." s"
set title "deviation from the bottom face"; set xlabel "T - T(bottom) [mK]"
dev = "< awk -F'\\t' '!/^#/ { if ($1 != t) { t = $1; b = $4 } printf \"%s\\t%s\\t%.17g\\n\", $1, $2, ($4 - b)*1e3 }' out/bend_cn/profiles.tsv"
plot for [k in "1 3 5 10 20 30"] dev u (abs($1-k)<1e-9 ? $3 : 1/0):($2*1e6) w lp lw 2 t "t = ".k." s"
unset multiplot
