#!/bin/sh
# Install the Debian packages given as arguments when any is missing.
# As root it runs apt-get; otherwise it prints the exact command and fails.
missing=""
for p in "$@"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
if [ "$(id -u)" = 0 ]; then
  echo "deps: installing$missing" >&2
  export DEBIAN_FRONTEND=noninteractive
  { apt-get update -qq && apt-get install -y -qq --no-install-recommends $missing; } >&2 || {
    echo "deps: apt-get failed; run: apt-get update && apt-get install -y$missing" >&2; exit 1; }
else
  echo "deps: missing$missing; run as root: apt-get update && apt-get install -y$missing" >&2
  exit 1
fi
