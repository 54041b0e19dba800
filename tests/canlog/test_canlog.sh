#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# tb-canlog (issue 17): the userspace bus in can-utils' log format. (1) 2000 known frames
# (11- and 29-bit ids, DLC 0..8, remote frames) sent on a udpbus are logged by tb-canlog and
# read back by can-utils' log2asc, which parses the log without a CAN kernel: the same
# frames, ids, lengths and bytes, in order. (2) A station with the bench simulator on a
# udpbus: the log shows the node ids docs/can.md gives (master 1, drive 5, sensor 6): NMT,
# SDO 0x605/0x585 and 0x606/0x586, heartbeats 0x701/0x705/0x706, RPDO 0x205, TPDOs 0x185
# and 0x186 once per SYNC, the simulator's step marker 0x6F0.
set -uo pipefail
bin=$1 sender=$2 src=$3
command -v log2asc > /dev/null || { echo "SKIP: no log2asc (can-utils, deploy/install-deps.sh)"; exit 77; }
work=$(mktemp -d /tmp/tb-canlog-XXXXXX)
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$work"' EXIT
export CYCLONEDDS_URI="file://$src/deploy/cyclonedds/loopback.xml"
fail=0 n=2000 bus="udpbus:canlog$$"

wait_listening() { # the log's stderr says it has joined the bus
  for _ in $(seq 100); do grep -q "listening on" "$1" 2> /dev/null && return 0; sleep 0.1; done
  echo "FAIL: tb-canlog did not start: $(cat "$1")"; return 1
}

"$bin/tb-canlog" --bus "$bus" --ifname can0 --out "$work/a.log" --count $n 2> "$work/a.err" &
log=$!
wait_listening "$work/a.err" || exit 1
"$sender" "$bus" $n > "$work/sent.txt" || exit 1
wait $log || { echo "FAIL: tb-canlog exit $?: $(cat "$work/a.err")"; fail=1; }
tail -1 "$work/a.err"
grep -q "; lost 0, reordered 0, malformed 0, receive queue drops 0" "$work/a.err" \
  || { echo "FAIL: tb-canlog lost frames"; fail=1; }
head -3 "$work/a.log"
log2asc -I "$work/a.log" can0 > "$work/a.asc" || { echo "FAIL: log2asc refused the log"; fail=1; }
python3 - "$work/sent.txt" "$work/a.asc" <<'PY' || fail=1
import sys
sent = [l.split() for l in open(sys.argv[1])]
want = []
for f in sent:
    ident, eff, rtr, n = f[0], f[1] == "1", f[2] == "1", int(f[3])
    data = f[4] if len(f) > 4 else ""
    want.append((ident.upper() + ("x" if eff else ""), "r" if rtr else "d", n,
                 " ".join(data[i:i + 2] for i in range(0, len(data), 2))))
got = []
for line in open(sys.argv[2]):
    p = line.split()
    if len(p) >= 6 and p[3] == "Rx":  # time channel id Rx d|r dlc bytes...
        got.append((p[2].upper().replace("X", "x"), p[4], int(p[5]), " ".join(p[6:])))
print(f"sent {len(want)} frames; log2asc read {len(got)} from tb-canlog's log")
assert len(got) == len(want), "frame count"
bad = [(i, w, g) for i, (w, g) in enumerate(zip(want, got)) if w != g]
assert not bad, f"{len(bad)} frames differ, first: {bad[0]}"
ids = sorted({w[0] for w in want})
print("ids, lengths and bytes equal, in order; ids:", " ".join(ids))
PY

# (2) The bench's own bus: a station and the simulator, about 3 s.
bus2="udpbus:canlogb$$"
"$bin/tb-canlog" --bus "$bus2" --out "$work/b.log" --duration-s 3 2> "$work/b.err" &
log=$!
wait_listening "$work/b.err" || exit 1
"$bin/tb-benchsim" --bench "$src/deploy/benches/scenario-load-test.yaml" --bus "left=$bus2" \
  --no-dds --quiet > "$work/sim.log" 2>&1 &
sim=$!
"$bin/tb-station" --side left --can "$bus2" --config "$src/deploy/stations/station.yaml" --no-rt \
  --domain $(( 10 + $$ % 200 )) --partition "canlog-$$" > "$work/station.log" 2>&1 &
st=$!
wait $log || { echo "FAIL: tb-canlog exit $?"; fail=1; }
kill $st $sim 2> /dev/null; wait $st $sim 2> /dev/null
tail -1 "$work/b.err"
grep -q "; lost 0, reordered 0, malformed 0, receive queue drops 0" "$work/b.err" \
  || { echo "FAIL: tb-canlog lost frames of the bench's bus"; fail=1; }
log2asc -I "$work/b.log" can0 > "$work/b.asc" || { echo "FAIL: log2asc refused the bench log"; fail=1; }
python3 - "$work/b.asc" <<'PY' || fail=1
import collections, sys
ids = collections.Counter()
for line in open(sys.argv[1]):
    p = line.split()
    if len(p) >= 6 and p[3] == "Rx":
        ids[int(p[2], 16)] += 1
print("COB-IDs on the bench's bus:", ", ".join(f"{i:03X}:{n}" for i, n in sorted(ids.items())))
# docs/can.md: master 1, drive 5, sensor 6 (deploy/stations/station.yaml, tb-benchsim).
want = {0x000: "NMT", 0x080: "SYNC", 0x205: "RPDO1 drive 5", 0x185: "TPDO1 drive 5",
        0x186: "TPDO1 sensor 6", 0x605: "SDO to drive 5", 0x585: "SDO from drive 5",
        0x606: "SDO to sensor 6", 0x586: "SDO from sensor 6", 0x701: "heartbeat master 1",
        0x705: "heartbeat drive 5", 0x706: "heartbeat sensor 6", 0x6F0: "step marker"}
missing = [f"{i:03X} ({w})" for i, w in want.items() if ids[i] == 0]
assert not missing, "missing: " + ", ".join(missing)
# EMCY (0x080 + node) is on the list too, though not required: on a loaded machine a stall
# of the station longer than the drive's heartbeat timeout makes the drive send one.
extra = sorted(set(ids) - set(want) - {0x085, 0x086})
assert not extra, "ids docs/can.md does not list: " + ", ".join(f"{i:03X}" for i in extra)
assert ids[0x080] > 100, f"only {ids[0x080]} SYNCs"
for t in (0x185, 0x186, 0x205):  # one of each per SYNC (the capture's first and last
    # periods may be cut off: 2 at most)
    assert abs(ids[t] - ids[0x080]) <= 2, f"{t:03X}: {ids[t]} against {ids[0x080]} SYNCs"
print("node ids 1, 5, 6 as docs/can.md gives them; one RPDO and two TPDOs per SYNC")
PY
[ $fail = 0 ] && echo "tb-canlog: can-utils reads every frame"
exit $fail
