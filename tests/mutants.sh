#!/bin/sh
# mutants.sh -- mutation testing (make mutants): plant each bug of a list, one at a time, in
# a scratch copy of the repository and see the test suite fail.
#
# usage: tests/mutants.sh [-n] [-j JOBS] [-l LIST] [NAME...]
#   LIST   default tests/mutants.txt; NAME... runs only those mutants
#   JOBS   scratch copies worked in parallel (default 2)
#   -n     only check the list against the working tree (after a rebase: every original
#          text still found exactly once), run nothing
#
# The list: one mutant a line, four fields separated by " @@ ":
#   name @@ file @@ exact original text @@ replacement
# `file` may be a glob (src/rod/rod*.c): the original text must occur exactly once in all
# the files it matches together (code that moves between files stays found).  In the
# texts, \n stands for a newline and \\ for a backslash.  '#' starts a comment line.
#
# For each mutant: the text replaced in the scratch copy, the program and the suites
# built, then every suite of `make test` run (all but test_regress first, the quick ones
# first, stopping at the first that fails).  Verdicts:
#   killed        a suite failed (named in the table, with its first failing check)
#   SURVIVED      every suite passed
#   REGRESS ONLY  only test_regress failed: it compares outputs bit for bit with a record,
#                 which any change of an output fails; a bug that only it sees has no
#                 test with an independent answer, so this counts as a survivor
# and errors of the list (NOT FOUND, AMBIGUOUS, NO CHANGE, DOES NOT BUILD), which are not
# passes.  The unmutated copy must pass the whole suite first.  Exit status 0 iff every
# mutant is killed and the list has no error.  Table: stdout and out/mutants.tsv; logs of
# each mutant's build and suites in out/mutants/.
set -eu
JOBS=2
LIST=tests/mutants.txt
CHECK_ONLY=0
while [ $# -gt 0 ]; do
  case $1 in
  -n) CHECK_ONLY=1; shift ;;
  -j) JOBS=$2; shift 2 ;;
  -l) LIST=$2; shift 2 ;;
  -h|--help) sed -n '2,29p' "$0"; exit 0 ;;
  *) break ;;
  esac
done
ROOT=$(pwd)
[ -f "$LIST" ] || { echo "mutants: no list $LIST" >&2; exit 2; }
command -v perl >/dev/null || { echo "mutants: needs perl" >&2; exit 2; }
WORK=$(mktemp -d /tmp/lce_mutants.XXXXXX)
trap 'rm -rf "$WORK"' EXIT INT TERM
LOGS=$ROOT/out/mutants
rm -rf "$LOGS"
mkdir -p "$LOGS"

# ---- the list: validate every entry against the working tree ------------------------
# apply.pl FILE_GLOB: reads $MUT_OLD/$MUT_NEW; checks (dry run) or applies (MUT_APPLY=1)
cat > "$WORK/apply.pl" <<'EOF'
use strict; use warnings;
my ($glob) = @ARGV;
sub unesc { my $s = shift; $s =~ s/\\(n|\\)/$1 eq 'n' ? "\n" : "\\"/ge; return $s; }
my $old = unesc($ENV{MUT_OLD}); my $new = unesc($ENV{MUT_NEW});
if ($old eq $new) { print "NO CHANGE\n"; exit 1; }
my @files = grep { -f } glob($glob);
if (!@files) { print "NOT FOUND (no file $glob)\n"; exit 1; }
my ($hits, $where, $text) = (0, '', '');
for my $f (@files) {
    open my $fh, '<', $f or die; local $/; my $s = <$fh>; close $fh;
    my $pos = 0;
    while ((my $i = index($s, $old, $pos)) >= 0) { $hits++; $where = $f; $text = $s; $pos = $i + 1; }
}
if ($hits == 0) { print "NOT FOUND in $glob\n"; exit 1; }
if ($hits > 1) { print "AMBIGUOUS ($hits places in $glob)\n"; exit 1; }
if ($ENV{MUT_APPLY}) {
    my $i = index($text, $old);
    substr($text, $i, length $old) = $new;
    open my $fh, '>', $where or die; print $fh $text; close $fh;
}
print "$where\n";
EOF
: > "$WORK/list"
n=0; bad=0
while IFS= read -r line || [ -n "$line" ]; do
  case $line in ''|'#'*) continue ;; esac
  name=$(printf '%s\n' "$line" | awk -F' @@ ' '{print $1}')
  glob=$(printf '%s\n' "$line" | awk -F' @@ ' '{print $2}')
  old=$(printf '%s\n' "$line" | awk -F' @@ ' '{print $3}')
  new=$(printf '%s\n' "$line" | awk -F' @@ ' '{print $4}')
  nf=$(printf '%s\n' "$line" | awk -F' @@ ' '{print NF}')
  if [ "$#" -gt 0 ]; then
    want=0; for a in "$@"; do [ "$a" = "$name" ] && want=1; done
    [ $want = 1 ] || continue
  fi
  if [ "$nf" != 4 ]; then
    echo "mutants: $LIST: '$name': $nf fields, want 4 (name @@ file @@ original @@ replacement)" >&2
    bad=1; continue
  fi
  if ! where=$(MUT_OLD=$old MUT_NEW=$new perl "$WORK/apply.pl" "$glob"); then
    echo "mutants: $LIST: '$name': $where" >&2
    printf '%s\t%s\t%s\n' "$name" "$glob" "LIST ERROR: $where" >> "$WORK/errors"
    bad=1; continue
  fi
  n=$((n + 1))
  printf '%s\n' "$line" >> "$WORK/list"
done < "$LIST"
[ $n -gt 0 ] || { echo "mutants: no mutant to run" >&2; exit 2; }
if [ $CHECK_ONLY = 1 ]; then
  echo "mutants: $n entries found exactly once$([ $bad = 1 ] && echo '; the list has errors (above)')" >&2
  [ $bad = 0 ]; exit
fi

# ---- the unmutated copy: builds, passes every suite -----------------------------------
mkdir -p "$WORK/base"
git ls-files -co --exclude-standard | grep -v '^out/' | tar -cf - -T - | tar -xf - -C "$WORK/base"
echo "mutants: $n in the list; building and testing the unmutated copy" >&2
if ! (cd "$WORK/base" && make -s -j"$JOBS" tests >"$LOGS/base.build" 2>&1); then
  echo "mutants: the unmutated copy does not build (see $LOGS/base.build)" >&2
  exit 2
fi
# a suite that fails once on the unmutated copy gets one more try (a loaded machine makes
# some timing-dependent suites flaky); failing twice, there is nothing to measure
for t in "$WORK"/base/build/tests/test_*; do
  (cd "$WORK/base" && LCE_BIN=bin/lcebeam ./tests/run.sh "build/tests/$(basename "$t")") >>"$LOGS/base.test" 2>&1 && continue
  echo "mutants: $(basename "$t") failed on the unmutated copy; trying it once more" >&2
  if ! (cd "$WORK/base" && LCE_BIN=bin/lcebeam ./tests/run.sh "build/tests/$(basename "$t")") >>"$LOGS/base.test" 2>&1; then
    echo "mutants: the unmutated copy fails $(basename "$t") twice (see $LOGS/base.test): nothing to measure" >&2
    exit 2
  fi
done

# ---- the mutants, JOBS scratch copies in parallel ---------------------------------------
# Every suite but test_regress, the quick ones that see the most first (a killed mutant
# stops at its first failing suite; the verdict does not depend on the order).
ORDER=""
for t in review columns photochem light hard output heat accuracy faults split rod; do
  [ -x "$WORK/base/build/tests/test_$t" ] && ORDER="$ORDER build/tests/test_$t"
done
for t in "$WORK"/base/build/tests/test_*; do
  b=build/tests/$(basename "$t")
  case " $ORDER build/tests/test_regress " in *" $b "*) ;; *) ORDER="$ORDER $b" ;; esac
done
# run_one SLOT LINE: prints "name<TAB>file<TAB>verdict<TAB>by<TAB>seconds"
run_one() {
  slot=$1; line=$2
  name=$(printf '%s\n' "$line" | awk -F' @@ ' '{print $1}')
  glob=$(printf '%s\n' "$line" | awk -F' @@ ' '{print $2}')
  old=$(printf '%s\n' "$line" | awk -F' @@ ' '{print $3}')
  new=$(printf '%s\n' "$line" | awk -F' @@ ' '{print $4}')
  log=$LOGS/$name.log
  t0=$(date +%s)
  cd "$slot"
  file=$(MUT_OLD=$old MUT_NEW=$new MUT_APPLY=1 perl "$WORK/apply.pl" "$glob")
  verdict=SURVIVED; by=-
  if ! make -s tests >"$log" 2>&1; then
    verdict="DOES NOT BUILD"
  else
    for t in $ORDER; do
      if ! LCE_BIN=bin/lcebeam timeout 900 "$t" >"$log.suite" 2>&1; then
        first=$(grep -m1 -E ':[FE]:' "$log.suite" | sed 's/^tests\///' | cut -c1-100)
        verdict=killed; by="$(basename "$t"): ${first:-exit status}"
        cat "$log.suite" >> "$log"
        break
      fi
    done
    if [ "$verdict" = SURVIVED ] && ! LCE_BIN=bin/lcebeam timeout 900 build/tests/test_regress >"$log.suite" 2>&1; then
      verdict="REGRESS ONLY"; by=test_regress
    fi
    rm -f "$log.suite"
  fi
  cp "$WORK/base/$file" "$file"          # undo: the next mutant starts from the original
  printf '%s\t%s\t%s\t%s\t%s\n' "$name" "$file" "$verdict" "$by" $(( $(date +%s) - t0 ))
}
i=0
while [ $i -lt "$JOBS" ]; do
  cp -a "$WORK/base" "$WORK/slot$i"
  awk -v j="$JOBS" -v k=$i 'NR % j == k' "$WORK/list" > "$WORK/list$i"
  ( while IFS= read -r line; do run_one "$WORK/slot$i" "$line"; done < "$WORK/list$i" > "$WORK/res$i" ) &
  i=$((i + 1))
done
wait

# ---- the table ----------------------------------------------------------------------------
cat "$WORK"/res* > "$WORK/all"
[ -f "$WORK/errors" ] && awk -F'\t' '{print $1 "\t" $2 "\t" $3 "\t-\t0"}' "$WORK/errors" >> "$WORK/all"
{
  printf 'name\tfile\tverdict\tkilled by (suite: first failing check)\tseconds\n'
  sort "$WORK/all"
} > "$ROOT/out/mutants.tsv"
awk -F'\t' 'NR > 1 {printf "| %s | %s | %s | %s | %s |\n", $1, $2, $3, $4, $5}
            NR == 1 {print "| mutant | file | verdict | killed by | s |"; print "|---|---|---|---|---|"}' "$ROOT/out/mutants.tsv"
killed=$(awk -F'\t' '$3 == "killed"' "$WORK/all" | wc -l)
total=$(wc -l < "$WORK/all")
echo "mutants: $killed of $total killed (table: out/mutants.tsv, logs: out/mutants/)"
[ "$killed" -eq "$total" ] && [ $bad = 0 ]
