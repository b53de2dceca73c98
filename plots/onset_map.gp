# onset_map.gp -- heat map of the oscillation amplitude over J and alpha from a sweep's
# sweep.tsv (data/onset.sweep), with the static/oscillating boundary.
#   gnuplot -e "dir='out/onset'" plots/onset_map.gp      -> out/onset/onset_map.png
#   gnuplot -e "dir='out/onset'; out='plots/onset_map.png'" plots/onset_map.gp
#   make plot RUN=out/onset                               (plots/plot_run.sh: the same)
# Columns are found by their names in the header of sweep.tsv (J, alpha, status,
# osc_state, osc_amp_m, osc_amp_limit_m where the table has it).  Each cell says what is
# known (docs/sweep.md, "A point's label"):
#   settled on a cycle    limit_cycle, free_vibration     shade: osc_amp_m, filled circle
#   settled at rest       static                          shade 0, open circle
#   not settled, toward   growing, approaching_cycle      shade: osc_amp_limit_m (the
#     a cycle                                             amplitude it heads to) where
#                                                         known, else osc_amp_m; filled triangle
#   not settled, toward   decaying                        shade 0, open triangle
#     rest
#   undecided             shrinking (a decay that slows:  shade 0, open diamond
#                         to a cycle or to rest, not yet
#                         known), too_few_cycles,
#                         aperiodic, a point not complete
# so no cell is shaded as oscillating and marked at rest.  Oscillating (for the
# boundary) = on or heading to a cycle.  The boundary: for each alpha, every step
# between not oscillating and oscillating as J grows (onset upward, and where the
# oscillation stops again), drawn at the geometric mean of the two J (the threshold to
# within half a grid step, a factor 10^(1/8) on a 4-a-decade axis); DIR/onset_boundary.tsv
# lists them.
if (!exists("dir")) dir = 'out/onset'
if (!exists("out")) out = dir.'/onset_map.png'
pts = dir.'/onset_points.tsv'
bnd = dir.'/onset_boundary.tsv'
# log10 J, alpha, shade [mm], oscillating (0/1), state, class (0 rest, 1 cycle, 2 not
# settled toward a cycle, 3 not settled toward rest, 4 undecided) -- rows in the spec's order
system(sprintf("awk -F'\t' 'NR == 1 { sub(/^# /, \"\"); for (i = 1; i <= NF; i++) c[$i] = i; next } \
  { s = $c[\"osc_state\"]; ok = $c[\"status\"] == \"complete\"; a = ok ? 1e3 * $c[\"osc_amp_m\"] : 0; \
    l = (\"osc_amp_limit_m\" in c) ? $c[\"osc_amp_limit_m\"] : \"nan\"; \
    k = 4; if (ok && (s == \"limit_cycle\" || s == \"free_vibration\")) k = 1; else if (ok && s == \"static\") k = 0; \
    else if (ok && (s == \"growing\" || s == \"approaching_cycle\")) k = 2; else if (ok && s == \"decaying\") k = 3; \
    if (k == 2 && l != \"nan\" && l != \"-\") a = 1e3 * l; if (k == 0 || k == 3 || k == 4) a = 0; \
    printf \"%%.9g\\t%%s\\t%%.9g\\t%%d\\t%%s\\t%%d\\n\", log($c[\"J\"]) / log(10), $c[\"alpha\"], a, \
           (k == 1 || k == 2), s, k }' '%s/sweep.tsv' > '%s'", dir, pts))
# per alpha, as J grows: where it starts to oscillate (onset) and where it stops again
# (the window closes at high J: the beam settles into a steady bent state)
# (two blocks: onsets, then, after two blank lines, the offsets)
system(sprintf("sort -t '\t' -k2,2g -k1,1g '%s' | awk -F'\t' '{ m = (pj + $1) / 2; \
    if ($2 == pa && po == 0 && $4 == 1) on = on sprintf(\"%%.6g\\t%%s\\t%%.6g\\tonset\\n\", m, $2, 10^m); \
    if ($2 == pa && po == 1 && $4 == 0) off = off sprintf(\"%%.6g\\t%%s\\t%%.6g\\toffset\\n\", m, $2, 10^m); \
    pa = $2; pj = $1; po = $4 } \
  END { printf \"# log10_J\\talpha\\tJ\\tedge\\n%%s\\n\\n%%s\", on, off }' > '%s'", pts, bnd))
set terminal pngcairo size 1000,740 enhanced font "Sans,13" linewidth 1.4 rounded
set output out
set datafile separator "\t"
set datafile commentschars "#"
scn = system(sprintf("awk -F' = ' '$1 == \"scene\" { sub(/[.]scene$/, \"\", $2); print $2 }' '%s/sweep.spec'", dir))
set title sprintf('Onset of self-oscillation (%s): tip amplitude over light intensity and angle', scn) noenhanced
set xlabel 'J  [W/m^2]'
set ylabel '{/Symbol a}  [rad]  (light direction from the vertical)'
set cblabel 'amplitude of tip y: the cycle or where it heads  [mm]'
set format x '10^{%.1f}'
set xtics 0.5 out nomirror
set ytics out nomirror
set tics front
set palette defined (0 '#f7fbff', 0.25 '#c6dbef', 0.5 '#6baed6', 0.75 '#2171b5', 1 '#08306b')
stats pts using 1:2 nooutput
nj = real(system(sprintf("cut -f1 '%s' | sort -u | wc -l", pts)))
na = real(system(sprintf("cut -f2 '%s' | sort -u | wc -l", pts)))
hx = (STATS_max_x - STATS_min_x) / (nj - 1) / 2; hy = (STATS_max_y - STATS_min_y) / (na - 1) / 2
set xrange [STATS_min_x - hx : STATS_max_x + hx]
set yrange [STATS_min_y - hy : STATS_max_y + hy]
set key below horizontal maxcols 2 width -6
mark(k) = k == 1 ? 7 : k == 0 ? 6 : k == 2 ? 9 : k == 3 ? 8 : 12
plot pts using 1:2:3 with image notitle, \
     pts using 1:2:(mark($6)) with points pt variable ps 1.3 lc rgb '#d62728' notitle, \
     NaN with points pt 7 ps 1.3 lc rgb '#d62728' title 'limit cycle (settled)', \
     NaN with points pt 6 ps 1.3 lc rgb '#d62728' title 'at rest (settled)', \
     NaN with points pt 9 ps 1.3 lc rgb '#d62728' title 'not settled: toward a cycle (shade: its amplitude)', \
     NaN with points pt 8 ps 1.3 lc rgb '#d62728' title 'not settled: toward rest', \
     NaN with points pt 12 ps 1.3 lc rgb '#d62728' title 'undecided (shrinking, too few cycles, aperiodic, not run)', \
     bnd index 0 using 1:2 with linespoints lw 2.5 pt 2 ps 1.5 lc rgb '#000000' title 'onset: starts to oscillate', \
     bnd index 1 using 1:2 with linespoints lw 2.5 dt 2 pt 2 ps 1.5 lc rgb '#000000' title 'stops again'
