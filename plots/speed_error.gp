# speed against error (make bench): headline error against the full model vs solve time,
# one curve per scene (data/bench.tsv; columns: 5 wall_s, 9-11 e1-e3).
# (not plots/common.gp: that one describes a run folder)
set encoding utf8
set terminal pngcairo size 1000,620 enhanced font "Sans,13" linewidth 1.4 rounded
set output "plots/speed_error.png"
set datafile separator "\t"
set grid lc rgb "#e0e0e0" lw 0.8
set title "lcebeam: speed against error vs the full model (data/bench.tsv)"
set logscale xy; set format x "10^{%L}"; set format y "10^{%L}"
set xlabel "solve time wall\\_s [s] (median)"; set ylabel "error against the full model"
set key top right font ",9"
set arrow from graph 0, first 1e-4 to graph 1, first 1e-4 nohead dt 3 lc rgb "gray"
plot "< awk -F'\\t' '$1==\"photostress\" && $2 ~ /^r/' data/bench.tsv" u 5:11 w lp lw 2 pt 7 t "photostress: history / sat.", \
     "< awk -F'\\t' '$1==\"bend\" && $2 ~ /^r/' data/bench.tsv" u 5:10 w lp lw 2 pt 5 t "bend: max_t |tip| / L (quad\\_s = 2)", \
     "< awk -F'\\t' '$1==\"bend\" && $2 ~ /^q/' data/bench.tsv" u 5:10 w lp lw 2 pt 4 dt 2 t "bend, quad\\_s = 1 (2nd order)", \
     "< printf '0.2\\t4e-5\\n'" u 1:2 w p pt 3 ps 2 lw 2 t "bend: SciPy Radau 50x8 (0.2 s, 4e-5)", \
     "< awk -F'\\t' '$1==\"oscill\" && $2 ~ /^r/' data/bench.tsv" u 5:9 w lp lw 2 pt 9 t "oscill: frequency (rel.)"
