#!/bin/bash
# SPDX-License-Identifier: Apache-2.0
# ctest entry (label integration): the SocketCAN test's master and device as two processes on the udpbus.
# usage: test-udpbus.sh BINDIR OUTDIR
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ "${1:-}" = "--help" ] || [ $# -lt 2 ]; then
  echo "usage: test-udpbus.sh BINDIR OUTDIR"
  echo "Runs tb_can_pdo_peer device and master on a udpbus of their own for 1.2 s at 1 kHz"
  echo "and checks that each received exactly what the other sent (no logger on a udpbus)."
  [ "${1:-}" = "--help" ] && exit 0 || exit 2
fi
bin="$1" out="$2"
rm -rf "$out" && mkdir -p "$out" && cd "$out" || exit 1
spec="udpbus:pdo-$$"
"$bin/tb_can_pdo_peer" device --spec "$spec" --node 5 --sent device-sent.log \
  --received device-received.log --ready device.ready --json >device.json &
dpid=$!
for _ in $(seq 500); do [ -f device.ready ] && break; sleep 0.01; done
if [ ! -f device.ready ]; then
  echo "test-udpbus: device never became ready"
  kill $dpid
  exit 1
fi
"$bin/tb_can_pdo_peer" master --spec "$spec" --node 5 --duration-s 1.2 --sent master-sent.log \
  --received master-received.log --json >master.json
mst=$?
wait $dpid
dst=$?
cat master.json device.json
[ $mst -eq 0 ] && [ $dst -eq 0 ] || { echo "test-udpbus: master $mst, device $dst"; exit 1; }
python3 "$here/compare-candump.py" "$out" --node 5 --no-candump --min-cycles 1200
