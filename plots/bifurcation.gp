# bifurcation.gp -- the bifurcation diagram (plots/bifurcation.sh writes its tables):
#   (a) limit-cycle amplitude of the tip against J: the last 10 s of the runs started
#       near rest (tip_angle0 = -0.05; grey where still growing at the end) and at large
#       amplitude (-1), a fit a (J - J_c)^beta to the saturated ones, the Hopf point J_c of
#       the analysis;
#   (b) the envelopes: every run's tip amplitude against time.
#   gnuplot -e "dir='DIR'; Jc=738.36; out='plots/bifurcation.png'; scene='oscill'" plots/bifurcation.gp
#   (optional: tend, the runs' length [s]; fitmax, fit only the points with J < fitmax;
#   logx = 1, J on a log axis)
if (!exists("dir")) dir = 'out/bifurcation'
if (!exists("out")) out = 'plots/bifurcation.png'
set encoding utf8
set terminal pngcairo size 1200,540 enhanced font "Sans,12" linewidth 1.4 rounded
set output out
set datafile separator "\t"
set datafile commentschars "#"
set grid lc rgb "#e0e0e0" lw 0.8 dt 1
set tics out nomirror
set key samplen 2.5 spacing 1.2
set linetype 1 lc rgb "#0072B2" lw 2.2 pt 7 ps 1.3
set linetype 2 lc rgb "#D55E00" lw 2.2 pt 6 ps 1.6
set linetype 3 lc rgb "#009E73" lw 1.8 pt 2 ps 1.4
set linetype 4 lc rgb "#999999" lw 1.5 dt 2
L = 5e-3
tab = dir.'/bifurcation.sorted'
if (!exists("scene")) scene = ''
if (!exists("tend")) tend = 400
if (!exists("fitmax")) fitmax = 1e300
if (!exists("logx")) logx = 0
summ = dir.'/stability/summary.tsv'
key(k) = system(sprintf("awk -F'\\t' '$1==\"%s\" {print $2; exit}' '%s'", k, summ))
ttl = sprintf("%s: tau = %s s, damping = %s 1/s, eta = %s Pa s, alpha = %.4g: the Hopf point and the limit cycles", \
      scene, key("tau"), key("damping"), key("eta"), real(key("alpha")))
set multiplot layout 1,2 title ttl noenhanced

set title "(a) tip amplitude of the limit cycle"
set xlabel "J  [W/m^2]"
set ylabel "amplitude of tip y / L"
set key top left Left reverse font ",10"
set arrow 1 from Jc, graph 0 to Jc, graph 1 nohead lt 4
set label 1 sprintf("J_c = %.2f\n(analysis)", Jc) at Jc, graph 0.55 offset 0.6,0 font ",10" tc rgb "#666666"
set yrange [0:*]
set autoscale x
set offsets graph 0.04, graph 0.04, graph 0.6, 0   # room for the key above the points
if (logx) set logscale x
sat(g) = abs(g) < 1e-3                      # growth at the end: saturated
f(x) = x > Jc ? a * (x - Jc)**b : 0
fc(x) = x < Jc + 1.5 * (fitmax - Jc) ? f(x) : 1/0   # the fit drawn near its points
a = 0.06; b = 0.4
set fit quiet logfile '/dev/null'
fit f(x) tab u ($1 > Jc && $1 < fitmax && sat($4) ? $1 : 1/0):($3/L) via a, b
set label 2 sprintf("fit a (J - J_c)^{/Symbol b} to the saturated points%s: {/Symbol b} = %.2f", \
    fitmax < 1e300 ? sprintf(" with J < %g", fitmax) : "", b) at graph 0.03, graph 0.66 font ",10"
plot fc(x) w l lt 4 lw 1.2 t "", \
     tab u ($2 > -0.5 && sat($4) ? $1 : 1/0):($3/L) w p lt 1 t "limit cycle, started near rest (tip\\_angle0 = -0.05)", \
     tab u ($2 < -0.5 && sat($4) ? $1 : 1/0):($3/L) w p lt 2 t "limit cycle, started at large amplitude (tip\\_angle0 = -1)", \
     tab u ($4 > 1e-3 ? $1 : 1/0):($3/L) w p pt 9 ps 1.3 lc rgb "#999999" t sprintf("still growing at t = %g s", tend), \
     tab u ($2 > -0.5 && $4 < -1e-3 ? $1 : 1/0):($3/L) w p pt 11 ps 1.3 lc rgb "#0072B2" t sprintf("decaying at t = %g s, from near rest", tend), \
     tab u ($2 < -0.5 && $4 < -1e-3 ? $1 : 1/0):($3/L) w p pt 11 ps 1.3 lc rgb "#D55E00" t sprintf("decaying at t = %g s, from large amplitude", tend)
unset arrow 1
unset label 1
unset label 2
unset logscale x
set offsets 0, 0, 0, 0
set autoscale x

set title "(b) envelopes: half the range of tip y in 2-s windows"
set xlabel "t  [s]"
set ylabel "amplitude / L"
set logscale y
set format y "10^{%L}"
set yrange [1e-5:1]
set key bottom right font ",9"
set palette defined (0 '#440154', 0.33 '#3b528b', 0.66 '#21918c', 1 '#b5de2b')
set cblabel "J  [W/m^2]"
set colorbox
plot dir.'/envelope_small.tsv' u 3:($4/L):1 w l lw 1.6 lc palette t "started near rest (solid)", \
     dir.'/envelope_large.tsv' u 3:($4/L):1 w l lw 1.4 dt (6,4) lc palette t "started at large amplitude (dashed)"
unset multiplot
