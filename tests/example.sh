#!/bin/sh
# make example: install into a temporary prefix, build examples/tip.c against it with
# pkg-config (the shared library, found through its rpath), run it, and check its line
# against the command line's history.tsv row at t = 3 (the same bits, %.17g); then the
# static library the same way; then make uninstall leaves nothing.
# usage: tests/example.sh SCRATCH BIN
set -eu
dir=$1 bin=$2
rm -rf "$dir" && mkdir -p "$dir"
make --no-print-directory install PREFIX="$dir/prefix" >"$dir/install.log"
export PKG_CONFIG_PATH="$dir/prefix/lib/pkgconfig"
cc=${CC:-cc}
$cc -std=c11 -Wall -Wextra -Werror examples/tip.c $(pkg-config --cflags --libs lcebeam) \
  -Wl,-rpath,"$dir/prefix/lib" -o "$dir/tip"
$cc -std=c11 -Wall -Wextra -Werror examples/tip.c $(pkg-config --static --cflags lcebeam) \
  "$dir/prefix/lib/liblcebeam.a" $(pkg-config --static --libs-only-other --libs-only-L lcebeam) \
  $(pkg-config --libs lapacke openblas) -lm -o "$dir/tip-static"
"$bin" run data/bend.scene --out "$dir/cli" >/dev/null 2>&1
row=$(awk -F'\t' '$1 == "3" { print $2, $3 }' "$dir/cli/history.tsv")
want="lcebeam $(cat VERSION): bend, t = 3 s: tip_x = ${row% *} m, tip_y = ${row#* } m"
ldd "$dir/tip" | grep -q "$dir/prefix/lib/liblcebeam.so.$(cut -d. -f1 VERSION)" || {
  echo "example: tip does not load the installed liblcebeam.so"; exit 1; }
for t in tip tip-static; do
  got=$("$dir/$t")
  if [ "$got" != "$want" ]; then
    echo "example: $t printed '$got', want '$want'"; exit 1
  fi
done
make --no-print-directory uninstall PREFIX="$dir/prefix" >/dev/null
left=$(find "$dir/prefix" -type f -o -type l)
[ -z "$left" ] || { echo "example: make uninstall left $left"; exit 1; }
echo "example: examples/tip.c against an install (shared and static): $got"
