# Fig. 5d: top-minus-bottom photo strain at S = 0.1 L.
load "plots/common.gp"
set output "plots/fig5d_deps.png"
set title "oscill: {/Symbol e}_p^{top} - {/Symbol e}_p^{bottom} at S = 0.1 L"
set xlabel "t [s]"; set ylabel "{/Symbol D}{/Symbol e}_p [-]"; unset key
plot "out/oscill/history.tsv" u 1:13 w l lw 1
