# speed against error (make bench): headline error against solve time, one curve per scene.
load "plots/common.gp"
set output "plots/speed_error.png"
set title "lcebeam: speed against error (data/bench.tsv)"
set logscale xy; set format x "10^{%L}"; set format y "10^{%L}"
set xlabel "solve time wall\\_s [s] (median)"; set ylabel "error of the headline quantity"
set key bottom left
plot "< awk -F'\\t' '$1==\"photostress\" && $2 !~ /REF/' data/bench.tsv" u 4:10 w lp lw 2 pt 7 t "photostress: stress history / sat.", \
     "< awk -F'\\t' '$1==\"bend\" && $2 !~ /REF/' data/bench.tsv" u 4:9 w lp lw 2 pt 5 t "bend: max_t |tip| / L", \
     "< awk -F'\\t' '$1==\"oscill\" && $2 !~ /REF/' data/bench.tsv" u 4:8 w lp lw 2 pt 9 t "oscill: frequency (rel.)"
