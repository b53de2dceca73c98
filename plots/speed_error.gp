# speed against error (make bench): headline error against solve time, one curve per scene.
load "plots/common.gp"
set output "plots/speed_error.png"
set title "lcebeam: speed against error (data/bench.tsv)"
set logscale xy; set format x "10^{%L}"; set format y "10^{%L}"
set xlabel "solve time wall\\_s [s] (median)"; set ylabel "error of the headline quantity"
set key bottom right
plot "< awk -F'\\t' '$1==\"photostress\" && $2 !~ /REF/' data/bench.tsv" u 4:10 w lp lw 2 pt 7 t "photostress: stress history / sat.", \
     "< awk -F'\\t' '$1==\"bend\" && $2 ~ /^r/' data/bench.tsv" u 4:9 w lp lw 2 pt 5 t "bend: max_t |tip| / L (quad\\_s = 2, 4th order)", \
     "< awk -F'\\t' '$1==\"bend\" && $2 ~ /^q/' data/bench.tsv" u 4:9 w lp lw 2 pt 4 dt 2 t "bend, quad\\_s = 1 (2nd order)", \
     "< printf '0.2\\t4e-5\\n'" u 1:2 w p pt 3 ps 2 lw 2 t "bend: SciPy Radau 50x8 (0.2 s, 4e-5)", \
     "< awk -F'\\t' '$1==\"oscill\" && $2 !~ /REF/' data/bench.tsv" u 4:8 w lp lw 2 pt 9 t "oscill: frequency (rel.)"
