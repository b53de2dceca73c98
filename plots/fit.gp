# fit.gp -- one data column of a fit folder (lcebeam fit): the data with their sigma as
# error bars and the fitted model through them, the residuals (data - model) below with
# the +-sigma band.  The caller (plot_run.sh) sets run, out, footer, col (the column's
# name) and c (its column number in fit_history.tsv: data c, model c+1, residual c+2,
# sigma c+3).
# Self-contained (common.gp reads a run's history.tsv, which a fit folder has not).
set encoding utf8
set terminal pngcairo size 1000,760 enhanced font "Sans,13" linewidth 1.4 rounded
set output out
set datafile separator "\t"
set datafile commentschars "#"
set grid lc rgb "#e0e0e0" lw 0.8 dt 1
set tics out nomirror
set key samplen 2.5 spacing 1.2
set linetype 1 lc rgb "#0072B2" lw 2.2
set linetype 2 lc rgb "#D55E00" lw 2.2
set linetype 7 lc rgb "#000000" lw 2.2
set linetype 8 lc rgb "#999999" lw 1.5
if (exists("footer")) set label 99 footer at screen 0.995, 0.012 right font ",9" tc rgb "#888888"
summ = run."/summary.tsv"
tbl(n) = run."/".n.".tsv"
key(k) = system(sprintf("awk -F'\\t' '$1==\"%s\" {print $2; exit}' '%s'", k, summ))
num(k) = real(key(k))
esc_(s) = strstrt(s, "_") > 0 ? s[1:strstrt(s, "_") - 1]."\\_".esc_(s[strstrt(s, "_") + 1:]) : s
scene = esc_(key("scene"))
keys = key("fit_keys"); st = key("fit_status"); chi2 = num("fit_chi2"); dof = num("fit_dof")
noise = key("fit_noise")[1:9] eq "estimated" ? "sigma estimated from the residuals" : "sigma given"
set multiplot title sprintf("{/:Bold %s}: fit of %s to %s (%s; chi2/dof = %.3g, %s)", scene, esc_(keys), esc_(col), st, chi2 / dof, noise) font ",13"
set lmargin at screen 0.11; set rmargin at screen 0.97
set tmargin at screen 0.90; set bmargin at screen 0.40
unset xlabel; set ylabel esc_(col)." [SI]"; set format x ""
set key top right
plot tbl("fit_history") u 1:c:(column(c + 3)) w yerrorbars lt 8 pt 7 ps 0.5 t "data +- sigma", \
     "" u 1:(column(c + 1)) w l lt 1 t "model at the fitted values"
set tmargin at screen 0.36; set bmargin at screen 0.08
set format x "%g"; set xlabel "t [s]" offset 0,0.3; set ylabel "data - model"
plot tbl("fit_history") u 1:(column(c + 3)) w l lt 8 dt 2 t "+- sigma", "" u 1:(-column(c + 3)) w l lt 8 dt 2 t "", \
     "" u 1:(column(c + 2)) w p lt 2 pt 7 ps 0.5 t "residual", 0 w l lt 7 lw 0.8 t ""
unset multiplot
