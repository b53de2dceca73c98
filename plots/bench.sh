#!/bin/sh
# bench.sh -- speed against error for every scene, against the full model (make bench).
#
# The reference is the full model (plots/bench_lib.sh): every shortcut off (heat_model =
# cn, rod_solver = newton, decay = on) and refined in every parameter (REF); its own
# error is |REF - REF_HALF|/3.  For each scene:
#   - a ladder of rungs (resolutions, with the shortcuts the program takes at them: the
#     `shortcuts` column), each run BENCH_REPS times (default 5) with one thread: medians
#     of the solve time (`wall_s` of summary.tsv) and of the whole process;
#   - instructions of the whole process under callgrind (BENCH_CALLGRIND=0: skipped):
#     bend at every rung, photostress at r2 (default), oscill at r3 (default; ~10 min
#     under callgrind on a loaded machine);
#   - one row per shortcut: a run with it (the scene's defaults where they take it) and
#     the same run with that one shortcut off; the shortcut's own error = the one against
#     the other (same discretization); a shortcut the defaults do not take (bend's and
#     photostress's decay = off, the paper's neglect) is a row too: its run is the
#     defaults with it, the run without it the defaults; instructions of both runs
#     (callgrind, not for oscill: minutes each);
#   - every row judged against issue 11's target (bend max tip error 1e-4 L, photostress
#     history 1e-3 of saturation, oscill frequency 1e-3 and amplitude 1 %): ok / FAIL.
# Writes data/bench.tsv, data/bench_shortcuts.tsv, data/bench.md, plots/speed_error.png.
# The variants of issue 11 are plots/bench_variants.sh (make bench-variants).
#
# usage: plots/bench.sh BIN        (from the project root)
set -eu
BIN=${1:-bin/lcebeam}
REPS=${BENCH_REPS:-5}
CG=${BENCH_CALLGRIND:-1}
command -v valgrind >/dev/null 2>&1 || CG=0
OUT=out/bench
mkdir -p $OUT data
export OPENBLAS_NUM_THREADS=1
. plots/bench_lib.sh
cpu=$(grep -m1 'model name' /proc/cpuinfo 2>/dev/null | cut -d: -f2 | sed 's/^ *//')
machine="$cpu, $(nproc) cores, $(uname -sr)"
load0=$(cut -d' ' -f1-3 /proc/loadavg)
start=$(date +%s)

# ---- the ladders: "tag|settings" (the scene's default rung is named in DEFAULT) --------
# Each rung is the shipped scene (bend and photostress: decay = on) at that resolution.
ladder() {
  case $1 in
  photostress) cat <<'EOF2'
r1|n_s=6 n_z=3
r2|n_s=10 n_z=4
r3|n_s=20 n_z=4
r4|n_s=40 n_z=8
EOF2
  ;;
  bend) cat <<'EOF2'
r1|n_s=3 n_z=4
r2|n_s=4 n_z=4
r3|n_s=6 n_z=6
r4|n_s=6 n_z=8 dt=0.025
r5|n_s=8 n_z=8 dt=0.025
r6|n_s=12 n_z=12 dt=0.025
q1|quad_s=1 n_s=8 n_z=4
q2|quad_s=1 n_s=20 n_z=8
q3|quad_s=1 n_s=48 n_z=12
EOF2
  ;;
  oscill) cat <<'EOF2'
r0|n_s=12 dt=1e-3
r1|n_s=12 dt=5e-4
r2|n_s=16 dt=5e-4
r3|n_s=20 dt=5e-4
r4|n_s=24 dt=2.5e-4
r5|n_s=32 dt=2.5e-4
EOF2
  ;;
  esac
}
default_rung() { case $1 in photostress) echo r2 ;; bend) echo r3 ;; oscill) echo r3 ;; esac; }

# ---- the shortcuts: "name|settings that turn it off|settings of the run with it (empty:
# the defaults)|judged (yes/no)"; "no": the run without it is another discretization,
# not the shortcut's error (the order-4 closed form on 6 elements against Newton, order
# 2, on the elements tol chooses for it).  decay = off is not taken by bend's and
# photostress's defaults: its row is the defaults with decay = off against the defaults.
shortcut_list() {
  case $1 in
  bend) cat <<'EOF2'
two-scale heat|heat_model=cn||yes
closed-form rod (q2: quad_s = 1, same element as Newton)|quad_s=1 n_s=20 n_z=8 rod_solver=newton|quad_s=1 n_s=20 n_z=8|yes
closed-form rod (order 4) vs Newton at the discretization tol chooses for it (another discretization)|rod_solver=newton||no
decay off (the paper's neglect; not at the defaults)|decay=on|decay=off|yes
EOF2
  ;;
  photostress) cat <<'EOF2'
two-scale heat|heat_model=cn||yes
decay off (the paper's neglect; not at the defaults)|decay=on|decay=off|yes
EOF2
  ;;
  oscill) cat <<'EOF2'
decay off|decay=on||yes
generalized-alpha rho_inf = 0.75 (numerical damping)|rho_inf=1||yes
both|decay=on rho_inf=1||yes
EOF2
  ;;
  esac
}

# run_rung SCENE DIR REPS SETTINGS...: prints "wall process steps" (medians)
run_rung() {
  scene=$1; dir=$2; reps=$3; shift 3
  : > $dir.times
  i=0
  while [ $i -lt $reps ]; do run_once $scene $dir "$@" >> $dir.times; i=$((i + 1)); done
  wm=$(awk '{print $1}' $dir.times | median)
  pm=$(awk '{print $2}' $dir.times | median)
  echo "$wm $pm $(awk 'END {print $3}' $dir.times)"
}

echo "# machine: $machine; $REPS runs per rung, medians; OPENBLAS_NUM_THREADS=1; load average at start $load0" > data/bench.tsv
echo "# errors against the full model (REF); e1,e2,e3: photostress = rel. saturation stress, |t95| [s], max stress-history error / saturation; bend = |tip(3 s)|/L, max_t |tip|/L, -; oscill = rel. frequency, rel. amplitude (last 1 s), max envelope error per 1-s window / final amplitude; instr = instructions of the whole process (callgrind)" >> data/bench.tsv
echo "# scene	rung	settings	shortcuts	wall_s	process_s	steps	instr	e1	e2	e3	target	ref_e1	ref_e2	ref_e3" >> data/bench.tsv
echo "# scene	shortcut	off_with	base	own_e1	own_e2	own_e3	own_verdict	off_e1	off_e2	off_e3	off_verdict	instr_with	instr_without" > data/bench_shortcuts.tsv
SCENES=${BENCH_SCENES:-photostress bend oscill}
for scene in $SCENES; do
  echo "bench: $scene" >&2
  k=$(kind $scene)
  c=$(refdir $scene)
  refe=$(referr $k $c)
  def=$(default_rung $scene)
  # the reference rows
  for w in REF REF_HALF; do
    case $w in REF) d=$c/ref ;; *) d=$c/half ;; esac
    # shellcheck disable=SC2046
    set -- $(cat $d.time)
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t-\t%s\t-\t%s\n' $scene $w "$(ref_settings $scene $w)" "$(shortcuts $d)" \
      $1 $2 $3 "$(errors $k $d $c/ref | tr ' ' '\t')" "$(echo $refe | tr ' ' '\t')" >> data/bench.tsv
  done
  ladder $scene | while IFS='|' read tag settings; do
    d=$OUT/${scene}_$tag
    # shellcheck disable=SC2046,SC2086
    set -- $(run_rung $scene $d $REPS $settings)
    ins=-
    if [ $CG = 1 ] && { [ $scene = bend ] || [ $tag = $def ]; }; then
      # shellcheck disable=SC2086
      ins=$(instructions $scene $settings)
    fi
    e=$(errors $k $d $c/ref)
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' $scene $tag "$settings" "$(shortcuts $d)" $1 $2 $3 $ins \
      "$(echo $e | tr ' ' '\t')" "$(verdict $k "$e")" "$(echo $refe | tr ' ' '\t')" >> data/bench.tsv
  done
  # the shortcuts: the shortcut's own error (the run with it -- the defaults, or the
  # settings named -- against the same with it off) and the error of the run without it
  # against REF
  shortcut_list $scene | while IFS='|' read name off on judged; do
    don=$OUT/${scene}_sc_on; doff=$OUT/${scene}_sc_off
    # shellcheck disable=SC2086
    run_once $scene $don $on > /dev/null
    # shellcheck disable=SC2086
    run_once $scene $doff $off > /dev/null
    own=$(errors $k $don $doff); eoff=$(errors $k $doff $c/ref)
    if [ "$judged" = yes ]; then ov=$(verdict $k "$own"); else ov="n/a"; fi
    iw=-; io=-
    if [ $CG = 1 ] && [ $k != osc ]; then
      # shellcheck disable=SC2086
      iw=$(instructions $scene $on); io=$(instructions $scene $off)
    fi
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' $scene "$name" "$off" "${on:-defaults}" "$(echo $own | tr ' ' '\t')" "$ov" \
      "$(echo $eoff | tr ' ' '\t')" "$(verdict $k "$eoff")" $iw $io >> data/bench_shortcuts.tsv
  done
done
load1=$(cut -d' ' -f1-3 /proc/loadavg)
took=$(( $(date +%s) - start ))
sed -i "1s|\$|; load average at the end $load1; took $took s|" data/bench.tsv

# data/bench.md: the tables docs/bench.md and the README quote
{
  echo "Machine: $machine. Medians of $REPS runs, one thread; load average $load0 (start), $load1 (end); $took s."
  echo "Errors against the full model (every shortcut off, refined in every parameter); target: bend max tip error <= 1e-4 L,"
  echo "photostress history <= 1e-3 of saturation, oscill frequency <= 1e-3 and amplitude <= 1 %."
  echo
  echo "| scene | rung | settings | shortcuts | solve wall_s | process s | steps | instructions | error 1 | error 2 | error 3 | target |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
  awk -F'\t' '!/^#/ { ins = ($8 == "-") ? "-" : sprintf("%.4g M", $8 / 1e6); v = ($12 == "FAIL") ? "**FAIL**" : $12
    printf "| %s | %s | `%s` | %s | %.4g | %.4g | %s | %s | %s | %s | %s | %s |\n", $1,$2,$3,$4,$5,$6,$7,ins,$9,$10,$11,v}' data/bench.tsv
  echo
  echo "Reference error (Richardson, |REF - REF_HALF|/3):"
  awk -F'\t' '!/^#/ && $2=="REF" {printf "%s: %s %s %s; ", $1, $13, $14, $15}' data/bench.tsv
  echo
  echo
  echo "Shortcuts (own error: the run with the shortcut against the same run with it off; the run with it is the defaults"
  echo "unless named; instructions: callgrind, whole process):"
  echo
  echo "| scene | shortcut | run with it | turned off by | own error 1 | own error 2 | own error 3 | own vs target | without it vs full model: e1 | e2 | e3 | | instructions with / without |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
  awk -F'\t' 'function m(x) { return (x == "-" || x == "") ? "-" : sprintf("%.4g M", x / 1e6) }
    !/^#/ { v = ($8 == "FAIL") ? "**FAIL**" : $8; w = ($12 == "FAIL") ? "**FAIL**" : $12
    printf "| %s | %s | `%s` | `%s` | %s | %s | %s | %s | %s | %s | %s | %s | %s / %s |\n", $1,$2,$4,$3,$5,$6,$7,v,$9,$10,$11,w,m($13),m($14)}' data/bench_shortcuts.tsv
} > data/bench.md
if command -v gnuplot >/dev/null 2>&1; then gnuplot plots/speed_error.gp; fi
cat data/bench.md
