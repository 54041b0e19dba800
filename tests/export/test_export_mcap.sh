#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# tb-recorder export --format mcap (issue 17): a run written by export_fixture (2 sides x 3000
# samples at 1 kHz, simulator truth at 100 Hz, wall stamps at a quarter of station time as in a slow lock-step run) is
# exported and read back by mcap_check.py, a reader of the MCAP specification independent of
# the writer: structure, CRCs, zstd chunks, indexes, summary, counts = the tables' rows, and
# values and log times of samples, status, alarms and run control against the database. A
# planted error (one byte of a chunk changed) must make the reader fail. @mcap/core, the
# MCAP project's reader, reads it too (where node and npm are). A station-time
# window keeps the messages inside it only.
set -uo pipefail
bin=$1 fixture=$2 src=$3 cache=${4:-}
work=$(mktemp -d /tmp/tb-mcap-XXXXXX)
trap 'rm -rf "$work"' EXIT
command -v zstd > /dev/null || { echo "SKIP: no zstd command (deploy/install-deps.sh)"; exit 77; }
fail=0
"$fixture" "$work/run.db" run-7 3000 || exit 1
"$bin/tb-recorder" export --db "$work/run.db" --format mcap --out "$work/run.mcap" || exit 1
python3 "$src/tests/export/mcap_check.py" "$work/run.mcap" "$work/run.db" run-7 || fail=1

# The MCAP project's own reader, @mcap/core (npm, with fzstd for zstd), as Foxglove reads
# files: installed once into the build folder; where node or the npm registry is missing
# this part is left out and says so (the reader above still judges the file).
if [ -n "$cache" ] && command -v node > /dev/null && command -v npm > /dev/null; then
  if [ ! -d "$cache/node_modules/@mcap/core" ] || [ ! -d "$cache/node_modules/fzstd" ]; then
    mkdir -p "$cache"
    (cd "$cache" && npm install --no-audit --no-fund --silent @mcap/core@2.2.2 fzstd@0.1.1) \
      > "$work/npm.log" 2>&1 || echo "not checked with @mcap/core: npm install failed: $(tail -2 "$work/npm.log")"
  fi
  if [ -d "$cache/node_modules/@mcap/core" ]; then
    NODE_PATH="$cache/node_modules" node "$src/tests/export/mcap_core_check.mjs" "$work/run.mcap" \
      > "$work/core.json" 2> "$work/core.err" || { echo "FAIL: @mcap/core: $(tail -3 "$work/core.err")"; fail=1; }
    python3 - "$work/core.json" "$work/run.db" run-7 <<'PY' || fail=1
import json, sqlite3, sys
got = json.load(open(sys.argv[1]))
db = sqlite3.connect(sys.argv[2])
c = lambda sql: db.execute(sql, (sys.argv[3],)).fetchone()[0]
want = {"/left/samples": c("SELECT count(*) FROM samples WHERE run_id=? AND side=0"),
        "/right/samples": c("SELECT count(*) FROM samples WHERE run_id=? AND side=1"),
        "/left/status": c("SELECT count(*) FROM status WHERE run_id=? AND side=0"),
        "/right/status": c("SELECT count(*) FROM status WHERE run_id=? AND side=1"),
        "/alarms": c("SELECT count(*) FROM alarms WHERE run_id=?"),
        "/run_control": c("SELECT count(*) FROM run_control WHERE run_id=?")}
for kind in ("stream", "indexed", "statistics"):
    for t, n in want.items():
        assert got[kind].get(t, 0) == n, f"@mcap/core {kind}: {t} {got[kind].get(t, 0)} != {n}"
assert got["indexed_in_time_order"] and got["metadata"] == ["trackbench_run"]
assert set(got["schemas"].values()) == {"jsonschema/json"}
print(f"@mcap/core: {got['records']} records, CRCs valid; stream, index and statistics"
      f" counts equal the tables' ({sum(want.values())} messages of the run's tables)")
PY
  fi
else
  echo "not checked with @mcap/core: no node/npm"
fi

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

if [ -n "$cache" ] && [ -d "$cache/node_modules/@mcap/core" ]; then
  if NODE_PATH="$cache/node_modules" node "$src/tests/export/mcap_core_check.mjs" "$work/bad.mcap" \
       > /dev/null 2> "$work/core-bad.err"; then
    echo "FAIL: @mcap/core accepted the file with a changed byte"; fail=1
  else
    echo "@mcap/core finds the planted error: $(grep -m1 -E '^Error' "$work/core-bad.err" | cut -c1-120)"
  fi
fi

# A window of station time 1.0 .. 1.5 s: samples 1000..1500 of each side, the status and
# truth rows of that span, nothing outside.
"$bin/tb-recorder" export --db "$work/run.db" --format mcap --run run-7 --from-s 1 --to-s 1.5 \
  --out "$work/win.mcap" 2> "$work/win.err" || { cat "$work/win.err"; exit 1; }
grep -q "run run-7: 1065 messages" "$work/win.err" \
  || { echo "FAIL: window: $(cat "$work/win.err") (want 2 x 501 samples + 2 x 6 status + 51 truth, 1.0 .. 1.5 s)"; fail=1; }
# Errors: --out is required; a run without samples has no time axis.
"$bin/tb-recorder" export --db "$work/run.db" --format mcap 2> "$work/err"; rc=$?
[ $rc = 2 ] && grep -q -- "--out FILE.mcap is required" "$work/err" || { echo "FAIL: no --out: $rc"; fail=1; }
"$bin/tb-recorder" export --db "$work/run.db" --format mcap --run nope --out "$work/x.mcap" 2> "$work/err"; rc=$?
[ $rc = 2 ] && grep -q "run nope: no control rate" "$work/err" || { echo "FAIL: unknown run: $rc $(cat "$work/err")"; fail=1; }
[ $fail = 0 ] && echo "MCAP export: valid, equal to the database, planted error caught"
exit $fail
