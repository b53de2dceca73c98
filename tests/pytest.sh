#!/bin/sh
# The Python package's tests (python/tests) against this build's shared library
# ($LCEBEAM_LIB) and program ($LCE_BIN), python/ on PYTHONPATH.  Fails when pytest fails,
# finds no test (exit 5), or skips any: a skipped check is not a passed one.
# usage: tests/pytest.sh PYTHON
py=${1:-/usr/bin/python3}
out=$(cd python && PYTHONPATH=. OPENBLAS_NUM_THREADS=1 "$py" -m pytest -q -p no:cacheprovider -rs tests 2>&1); rc=$?
printf '%s\n' "$out"
last=$(printf '%s\n' "$out" | tail -1)
case "$last" in *skipped*|*xfail*|*deselected*) echo "pytest: a test was skipped: make test fails"; exit 1;; esac
[ "$rc" -eq 0 ] || { echo "pytest: exit $rc"; exit 1; }
