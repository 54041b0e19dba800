#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The cost of DDS Security on station -> recorder (docs/security.md): sec_cost at the
# station's 1 kHz (latency) and back to back (throughput), plain and secured, one after the
# other in this one run, on loopback. Prints the figures; fails only when a leg received
# nothing (a benchmark: label bench, not run by tests/run).
set -uo pipefail
cost=$1 src=$2 secdir=$3 seconds=${4:-5}
export CYCLONEDDS_URI="file://$src/deploy/cyclonedds/loopback.xml" TB_SECURITY_DIR="$secdir"
fail=0
leg() { # MODE RATE: one publisher and one subscriber
  local mode=$1 rate=$2 domain=$(( 10 + ($$ + RANDOM) % 200 )) part="cost-$$-$RANDOM" out
  if [ "$mode" = plain ]; then export TB_INSECURE=1; else unset TB_INSECURE; fi
  "$cost" $domain "$part" sub $((seconds + 4)) > "$tmp" 2>/dev/null &
  local s=$!
  sleep 1
  "$cost" $domain "$part" pub "$rate" "$seconds" > /dev/null 2>&1
  wait $s || fail=1
  printf '%-8s %-14s %s\n' "$mode" "$([ "$rate" = 0 ] && echo back-to-back || echo "$rate Hz")" "$(cat "$tmp")"
}
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
for rate in 1000 0; do
  leg plain $rate
  leg secured $rate
done
exit $fail
