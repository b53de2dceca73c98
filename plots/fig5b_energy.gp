# Fig. 5b: total (kinetic + elastic) energy of the self-oscillating beam.
load "plots/common.gp"
set output "plots/fig5b_energy.png"
set title "oscill: energy (J = 10^4 W/m^2 from the right)"
set xlabel "t [s]"; set ylabel "energy [nJ]"; set key top left
plot "out/oscill/history.tsv" u 1:($9*1e9) w l lw 1.5 t "E_{kin} + E_{el}", "" u 1:($7*1e9) w l lc rgb "#bbbbbb" t "E_{kin}"
