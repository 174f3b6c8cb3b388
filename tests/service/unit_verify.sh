#!/usr/bin/env bash
# The generated units pass `systemd-analyze verify` (syntax, known keys, the
# socket naming its service). The service's ExecStart names the installed
# binary, which a build tree does not have yet: the copies checked here point
# at the built one. Usage: unit_verify.sh SOCKET_UNIT SERVICE_UNIT BUILT_PROBELESSD
set -euo pipefail
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cp "$1" "$dir/"
sed -E "s#^(ExecStart=)[^ ]+#\1$3#" "$2" > "$dir/$(basename "$2")"
out=$(systemd-analyze verify --man=no "$dir/$(basename "$1")" "$dir/$(basename "$2")" 2>&1) || {
  echo "$out"
  exit 1
}
# verify reports some problems without failing: any output is one.
if [ -n "$out" ]; then echo "$out"; exit 1; fi
echo "both units verify"
