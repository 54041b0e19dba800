#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# tb-recorder export --format mcap (issue 17): a run written by export_fixture (2 sides x 3000
# samples at 1 kHz, wall stamps at a quarter of station time as in a slow lock-step run) is
# exported and read back by mcap_check.py, a reader of the MCAP specification independent of
# the writer: structure, CRCs, zstd chunks, indexes, summary, counts = the tables' rows, and
# values and log times of samples, status, alarms and run control against the database. A
# planted error (one byte of a chunk changed) must make the reader fail. A station-time
# window keeps the messages inside it only.
set -uo pipefail
bin=$1 fixture=$2 src=$3
work=$(mktemp -d /tmp/tb-mcap-XXXXXX)
trap 'rm -rf "$work"' EXIT
command -v zstd > /dev/null || { echo "SKIP: no zstd command (deploy/install-deps.sh)"; exit 77; }
fail=0
"$fixture" "$work/run.db" run-7 3000 || exit 1
"$bin/tb-recorder" export --db "$work/run.db" --format mcap --out "$work/run.mcap" || exit 1
python3 "$src/tests/export/mcap_check.py" "$work/run.mcap" "$work/run.db" run-7 || fail=1

# Planted error: one byte inside the first chunk's compressed records.
python3 - "$work/run.mcap" "$work/bad.mcap" <<'PY'
import struct, sys
d = bytearray(open(sys.argv[1], "rb").read())
p = 8
while d[p] != 0x06:  # the first chunk
    p += 9 + struct.unpack("<Q", d[p + 1:p + 9])[0]
d[p + 9 + 8 * 3 + 4 + 4 + 4 + 8 + 200] ^= 0x01
open(sys.argv[2], "wb").write(d)
PY
if python3 "$src/tests/export/mcap_check.py" "$work/bad.mcap" "$work/run.db" run-7 > "$work/bad.out" 2>&1; then
  echo "FAIL: the reader accepted a file with a changed byte"; fail=1
else
  echo "planted error found: $(grep -m1 -E 'FAIL|Error|error' "$work/bad.out")"
fi

# A window of station time 1.0 .. 1.5 s: samples 1000..1500 of each side, nothing outside.
"$bin/tb-recorder" export --db "$work/run.db" --format mcap --run run-7 --from-s 1 --to-s 1.5 \
  --out "$work/win.mcap" 2> "$work/win.err" || { cat "$work/win.err"; exit 1; }
grep -q "run run-7: 1014 messages" "$work/win.err" \
  || { echo "FAIL: window: $(cat "$work/win.err") (want 2 x 501 samples + 2 x 6 status, 1.0 .. 1.5 s)"; fail=1; }
# Errors: --out is required; a run without samples has no time axis.
"$bin/tb-recorder" export --db "$work/run.db" --format mcap 2> "$work/err"; rc=$?
[ $rc = 2 ] && grep -q -- "--out FILE.mcap is required" "$work/err" || { echo "FAIL: no --out: $rc"; fail=1; }
"$bin/tb-recorder" export --db "$work/run.db" --format mcap --run nope --out "$work/x.mcap" 2> "$work/err"; rc=$?
[ $rc = 2 ] && grep -q "run nope: no control rate" "$work/err" || { echo "FAIL: unknown run: $rc $(cat "$work/err")"; fail=1; }
[ $fail = 0 ] && echo "MCAP export: valid, equal to the database, planted error caught"
exit $fail
