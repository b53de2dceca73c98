#!/bin/sh
# check_figures.sh -- the committed figures and data/headline.md are what the current code
# makes (issue 21 item 4): the runs of plots/make_plots.sh redone from scratch in DIR, the
# tables the figures draw (history, profiles, shapes, cycles of each run; run ids left
# out) against plots/figures.sha256, which `make plots` writes with the figures, and the
# headline table made from them against data/headline.md.  PNG bytes are not compared
# (they depend on gnuplot's version and fonts); a figure is current when its tables are
# and the record was written by the `make plots` that drew it.  Exit 0 when both match,
# 1 (with the files that differ) when not: then run `make plots` and commit the figures,
# plots/figures.sha256 and data/headline.md.
# usage: plots/check_figures.sh BIN DIR        (from the project root; `make check-figures`)
#        plots/check_figures.sh --digest DIR   the digests of DIR's tables (make_plots.sh)
set -eu
digest() { # DIR: one sha256sum line per table, named RUN/FILE
  ( cd "$1" && for f in */history.tsv */profiles.tsv */shapes.tsv */cycles.tsv; do
      [ -f "$f" ] || continue
      printf '%s  %s\n' "$(grep -v '^# run_id	' "$f" | sha256sum | cut -d' ' -f1)" "$f"
    done | LC_ALL=C sort -k2 )
}
if [ "${1:-}" = --digest ]; then digest "$2"; exit 0; fi
bin=${1:-bin/lcebeam}
P=${2:-build/check-figures}
rm -rf "$P"
mkdir -p "$P"
FIGURES=0 ./plots/make_plots.sh "$bin" "$P" >/dev/null
digest "$P" > "$P/figures.sha256"
./plots/headline.sh "$P" "$P/headline.md" >/dev/null
bad=0
if ! diff plots/figures.sha256 "$P/figures.sha256" > "$P/figures.diff"; then
  echo "check-figures: the figures' tables differ from plots/figures.sha256 (the committed figures predate the code):" >&2
  sed -n 's/^[<>] [0-9a-f]*  /  /p' "$P/figures.diff" | sort -u >&2
  bad=1
fi
if ! diff data/headline.md "$P/headline.md" > "$P/headline.diff"; then
  echo "check-figures: data/headline.md differs from what the current code makes:" >&2
  cat "$P/headline.diff" >&2
  bad=1
fi
[ $bad = 0 ] || { echo "check-figures: run make plots and commit plots/*.png, plots/*.gif, plots/figures.sha256, data/headline.md" >&2; exit 1; }
echo "check-figures: $(wc -l < "$P/figures.sha256") tables and data/headline.md as committed"
