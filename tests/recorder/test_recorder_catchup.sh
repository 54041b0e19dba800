#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Recorder integration test: two stations at 5 kHz; the recorder is killed with SIGKILL
# mid-run and restarted; it must catch up from the stations' durable history with every
# sample exactly once, no gap, and a database that passes SQLite's integrity check.
set -euo pipefail
bin=$1 src=$2
work=$(mktemp -d /tmp/tb-rec-XXXXXX)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$work"' EXIT
export CYCLONEDDS_URI="file://$src/deploy/cyclonedds/loopback.xml"
domain=$(( 10 + $$ % 200 )) part="rec-test-$$" run="run-$$" db="$work/rec.db"
rate=5000 dur=6

"$bin/tb-recorder" --db "$db" --domain $domain --partition $part --commit-ms 50 --quiet &
rec=$!
sleep 1
"$bin/../tests/fake_station" $domain $part $run left $rate $dur > "$work/left.count" &
left=$!
"$bin/../tests/fake_station" $domain $part $run right $rate $dur > "$work/right.count" &
right=$!
sleep 2.5
kill -9 $rec
wait $rec 2>/dev/null || true
echo "recorder killed at about 2.5 s into the run"
sleep 1
"$bin/tb-recorder" --db "$db" --domain $domain --partition $part --commit-ms 50 &
rec=$!
wait $left
wait $right
sleep 1.5
# Supervision sees the recorder's own status: both sides stored, how far behind it is.
"$bin/tbctl" --domain $domain --partition $part --timeout 3 status --json > "$work/status.json" || true
kill -TERM $rec
wait $rec || true

want_left=$(cat "$work/left.count") want_right=$(cat "$work/right.count")
q() { sqlite3 "$db" "$1"; }
got_left=$(q "SELECT count(*) FROM samples WHERE run_id='$run' AND side=0")
got_right=$(q "SELECT count(*) FROM samples WHERE run_id='$run' AND side=1")
gaps=$(q "SELECT count(*) FROM gaps")
integrity=$(q "PRAGMA integrity_check")
maxseq=$(q "SELECT max(seq) FROM samples WHERE run_id='$run' AND side=0")
echo "left: published $want_left stored $got_left; right: published $want_right stored $got_right;" \
     "gaps $gaps; integrity $integrity"
fail=0
[ "$got_left" = "$want_left" ] || { echo "FAIL: left sample count"; fail=1; }
[ "$got_right" = "$want_right" ] || { echo "FAIL: right sample count"; fail=1; }
[ "$want_left" = "$(( rate * dur ))" ] || { echo "FAIL: station published $want_left"; fail=1; }
[ "$maxseq" = "$(( want_left - 1 ))" ] || { echo "FAIL: max seq $maxseq"; fail=1; }
[ "$gaps" = 0 ] || { echo "FAIL: $gaps gaps"; fail=1; }
[ "$integrity" = ok ] || { echo "FAIL: integrity $integrity"; fail=1; }
python3 - "$work/status.json" "$want_left" <<'PY' || fail=1
import json, sys
rec = json.load(open(sys.argv[1]))["recorder"]
want = int(sys.argv[2])
stored, last = rec.get("samples_stored"), rec.get("last_seq")
print("tbctl sees the recorder:", {k: rec.get(k) for k in ("alive", "samples_stored", "last_seq", "gaps", "lag_s")})
# After a restart the recorder counts what it stored itself; its last seq is the station's.
assert rec.get("alive") is True, "recorder not alive"
assert last == [want - 1, want - 1], f"last_seq {last}"
assert stored[0] > 0 and stored[1] > 0, f"samples_stored {stored}"
assert rec.get("gaps") == 0
assert all(0 <= x < 30 for x in rec["lag_s"]), "lag"
PY
exit $fail
