#!/usr/bin/env bash
# The generated unit's exposure by systemd-analyze security (offline) must stay
# at or below the limit. Usage: unit_exposure.sh UNIT LIMIT
set -euo pipefail
line=$(systemd-analyze security --offline=yes "$1" 2>/dev/null | tail -n 1)
echo "$line"
exposure=$(echo "$line" | grep -oE '[0-9]+\.[0-9]+' | head -n 1)
awk -v e="$exposure" -v max="$2" 'BEGIN { exit !(e != "" && e <= max) }'
