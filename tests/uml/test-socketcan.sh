#!/bin/bash
# SPDX-License-Identifier: Apache-2.0
# ctest entry (label uml): SocketCAN for real in User-Mode Linux, compared against candump's log.
# usage: test-socketcan.sh BINDIR OUTDIR [DURATION_S]
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ "${1:-}" = "--help" ] || [ $# -lt 2 ]; then
  echo "usage: test-socketcan.sh BINDIR OUTDIR [DURATION_S]"
  echo "Boots UML (run-in-uml.sh), runs guest-socketcan.sh inside with the programs in BINDIR,"
  echo "then compares candump's log with the master's and the device's logs in OUTDIR."
  [ "${1:-}" = "--help" ] && exit 0 || exit 2
fi
bin="$1" out="$2" dur="${3:-1.2}"
rm -rf "$out"
mkdir -p "$out"
"$here/run-in-uml.sh" --helper "$bin/tb_uml_helper" --out "$out" --timeout 90 -- \
  sh "$here/guest-socketcan.sh" "$bin" "$dur"
rc=$?
echo "--- guest log ($out/guest.log)"
cat "$out/guest.log" 2>/dev/null
if [ $rc -ne 0 ]; then
  echo "test-socketcan: guest run failed with status $rc"
  exit 1
fi
# At least one second of SYNCs on candump's clock; at least 200 cycles (UML runs system
# calls slowly: 1 kHz is the target, a loaded 2-core host reaches less).
python3 "$here/compare-candump.py" "$out" --node 5 --min-span-s 1.0 --min-cycles 200
