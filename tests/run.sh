#!/bin/sh
# Run every Check suite given as argument; print a closing "N passed, N failed" line
# summed over the suites' own "Checks: N, Failures: F, Errors: E" lines.
pass=0; fail=0; bad=0
for t in "$@"; do
  out=$("$t" 2>&1); rc=$?
  printf '%s\n' "$out"
  line=$(printf '%s\n' "$out" | grep -E 'Checks: [0-9]+' | tail -1)
  n=$(printf '%s' "$line" | sed -n 's/.*Checks: \([0-9]*\).*/\1/p')
  f=$(printf '%s' "$line" | sed -n 's/.*Failures: \([0-9]*\).*/\1/p')
  e=$(printf '%s' "$line" | sed -n 's/.*Errors: \([0-9]*\).*/\1/p')
  if [ -z "$n" ]; then echo "$t: no Check summary (exit $rc)"; bad=1; continue; fi
  pass=$((pass + n - f - e)); fail=$((fail + f + e))
  [ "$rc" -ne 0 ] && bad=1
done
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ] && [ "$bad" -eq 0 ]
