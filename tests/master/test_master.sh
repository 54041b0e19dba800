#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# tb-master (and tbctl) against two stand-in stations on loopback DDS: a passing scenario
# with two runs and a profile change, then a station fault, a station loss (killed), a
# rejected configure, SIGINT to the master and a bad scenario file. In every failure the
# other station must be stopped by the master.
set -uo pipefail
bin=$1 src=$2 standin=$3
work=$(mktemp -d /tmp/tb-master-XXXXXX)
trap 'kill $(jobs -p) 2>/dev/null; wait 2>/dev/null; rm -rf "$work"' EXIT
export CYCLONEDDS_URI="file://$src/deploy/cyclonedds/loopback.xml"
domain=$(( 10 + $$ % 200 ))
scenario="$src/tests/master/short.yaml"
fail=0
n=0
check() { # check DESCRIPTION COMMAND...
  if "${@:2}"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi
}

start_stations() { # start_stations PARTITION [left options] -- [right options]
  local part=$1; shift
  local left=() right=() to=left
  for a in "$@"; do
    if [ "$a" = -- ]; then to=right; continue; fi
    if [ $to = left ]; then left+=("$a"); else right+=("$a"); fi
  done
  "$standin" --domain $domain --partition "$part" --side left "${left[@]}" > "$work/left.log" 2>&1 &
  lpid=$!
  "$standin" --domain $domain --partition "$part" --side right "${right[@]}" > "$work/right.log" 2>&1 &
  rpid=$!
  sleep 0.5
}

stop_stations() {
  kill -TERM $lpid $rpid 2>/dev/null
  wait $lpid 2>/dev/null; wait $rpid 2>/dev/null
}

master() { # master PARTITION [args]: runs tb-master, verdict JSON in $work/v.json
  local part=$1; shift
  "$bin/tb-master" --scenario "$scenario" --domain $domain --partition "$part" \
    --run-id "it-$$" --json --no-record "$@" > "$work/v.json" 2> "$work/master.log"
}

jq_py() { python3 -c "import json,sys; v=json.load(open('$work/v.json')); $1"; }

# 1. Everything passes.
start_stations "p1-$$"
master "p1-$$"; rc=$?
stop_stations
cat "$work/master.log"
check "pass: exit 0" [ $rc = 0 ]
check "pass: verdict" jq_py "assert v['verdict']=='pass', v"
check "pass: run ids" jq_py "r=[s['run_id'] for s in v['steps'] if s['kind']=='run']; assert r==['it-$$-r1','it-$$-r2'], r"
# run 1 lasts 2 s at 1 kHz: at least 0.9 x 2000 samples per side, none missing
check "pass: samples" jq_py "s=v['steps'][2]['sides']; assert all(x['samples']>=1800 and x['missing']==0 for x in s), s"
check "pass: distance run" jq_py "s=v['steps'][5]['sides']; assert all(x['distance_m']>=3 for x in s), s"
check "pass: stations end configured" grep -q "final configured" "$work/left.log"
check "pass: bench path passed on" jq_py "assert v['bench'].endswith('deploy/benches/vehicle.yaml'), v['bench']"

# 2. The right station faults 0.5 s into the first run: the master stops the left one.
start_stations "p2-$$" -- --fault-after 0.5
master "p2-$$"; rc=$?
stop_stations
check "fault: exit 1" [ $rc = 1 ]
check "fault: reason" jq_py "r=v['steps'][2]['reason']; assert 'right station stopping' in r and 'DRIVE_FAULT' in r, r"
check "fault: left stopped by command" grep -q "running -> stopping: stop command" "$work/left.log"
check "fault: left ends configured" grep -q "final configured" "$work/left.log"
check "fault: right ends in fault" grep -q "final fault" "$work/right.log"
check "fault: later steps not run" jq_py "assert [s['result'] for s in v['steps'][3:]]==['not_run']*5"

# 3. The right station dies 0.8 s into the run (no goodbye): loss by the status deadline.
start_stations "p3-$$" -- --die-after 0.8
start=$(date +%s.%N)
master "p3-$$"; rc=$?
stop_stations
check "loss: exit 1" [ $rc = 1 ]
check "loss: reason" jq_py "r=v['steps'][2]['reason']; assert 'right station lost' in r, r"
check "loss: left stopped by command" grep -q "running -> stopping: stop command" "$work/left.log"

# 4. The right station rejects the parameters.
start_stations "p4-$$" -- --reject
master "p4-$$"; rc=$?
stop_stations
check "reject: exit 1" [ $rc = 1 ]
check "reject: reason" jq_py "r=v['steps'][0]['reason']; assert 'right station rejected the parameters: vehicle_params.mass_kg' in r, r"

# 5. SIGINT to the master mid-run: both stations stopped, exit 130.
start_stations "p5-$$"
"$bin/tb-master" --scenario "$scenario" --domain $domain --partition "p5-$$" --json --no-record \
  > "$work/v.json" 2> "$work/master.log" &
mpid=$!
for _ in $(seq 100); do grep -q -- "-> running" "$work/left.log" && break; sleep 0.1; done
sleep 0.3
kill -INT $mpid
wait $mpid; rc=$?
stop_stations
check "signal: exit 130" [ $rc = 130 ]
check "signal: reason" jq_py "r=[s['reason'] for s in v['steps'] if s['result']=='fail']; assert r and 'signal 2' in r[0], r"
check "signal: left stopped" grep -q "running -> stopping: stop command" "$work/left.log"
check "signal: right stopped" grep -q "running -> stopping: stop command" "$work/right.log"
check "signal: default run id" jq_py "assert v['run_base'].startswith('master-test-20'), v['run_base']"

# 6. The left station tracks 0.3 rad/s off; the run allows 0.2 rad/s.
start_stations "p6-$$" --speed-error 0.3
master "p6-$$"; rc=$?
stop_stations
check "speed error: exit 1" [ $rc = 1 ]
check "speed error: reason" jq_py "r=v['steps'][2]['reason']; assert 'left station: max speed error 0.3 rad/s above 0.2' in r, r"
check "speed error: figures" jq_py "s=v['steps'][2]['sides']; assert abs(s[0]['max_speed_error_rad_s']-0.3)<1e-9 and s[1]['max_speed_error_rad_s']==0, s"

# 7. tbctl: status finds both stations by discovery; start holds the run and stops it;
# monitor shows them running; estop and reset; status with no stations fails.
tb() { "$bin/tbctl" --domain $domain --partition "p7-$$" --timeout 3 "$@"; }
start_stations "p7-$$" --auto-ready -- --auto-ready
tb status --json > "$work/v.json"; rc=$?
check "tbctl status: exit 0" [ $rc = 0 ]
check "tbctl status: both ready" jq_py "assert [s['state'] for s in v['stations']]==['ready','ready'], v"
check "tbctl status: loop and CAN" jq_py "s=v['stations'][0]; assert s['loop']['control_rate_hz']==1000 and s['can']['bus_load']==0.31, s"
check "tbctl status: discovery" jq_py "t=v['discovery']['topics']; assert t['tb_station_status']['writers']==2 and v['discovery']['participants']==2, v['discovery']"
# typed data for generic tools: the type name on the wire and XTypes type information
check "tbctl status: typed topics" jq_py "t=v['discovery']['topics']['tb_station_samples']; assert t['type']=='tb::StationSampleBatch' and t['type_info'], t"
tb start --duration-s 1.5 --run-id ctl-run 2> "$work/start.err" & spid=$!
sleep 0.8
tb monitor --count 2 --interval-s 0.2 > "$work/monitor.out"; rc=$?
wait $spid; src=$?
check "tbctl start: exit 0" [ $src = 0 ]
check "tbctl start: ran and stopped" grep -q "running -> stopping: stop command" "$work/left.log"
check "tbctl start: run id" grep -q "ready -> running: ctl-run" "$work/right.log"
check "tbctl monitor: exit 0" [ $rc = 0 ]
check "tbctl monitor: 2 lines per side" [ "$(grep -c ' running ' "$work/monitor.out")" = 4 ]
tb estop 2> "$work/estop.err"; rc=$?
check "tbctl estop: exit 0" [ $rc = 0 ]
check "tbctl estop: estop" grep -q "left station estop" "$work/estop.err"
tb reset 2> "$work/reset.err"; rc=$?
check "tbctl reset: idle" grep -q "right station idle" "$work/reset.err"
tb start 2> "$work/start2.err"; rc=$?
check "tbctl start when idle: exit 1" [ $rc = 1 ]
check "tbctl start when idle: says why" grep -q "left station is idle, not ready" "$work/start2.err"
stop_stations
"$bin/tbctl" --domain $domain --partition "none-$$" --timeout 0.5 status > "$work/none.out"; rc=$?
check "tbctl status without stations: exit 1" [ $rc = 1 ]
check "tbctl status without stations: not found" grep -q "left   not found" "$work/none.out"
"$bin/tbctl" frobnicate 2> /dev/null; rc=$?
check "tbctl bad command: exit 2" [ $rc = 2 ]

# 8. tbctl start interrupted by SIGINT: stops both stations, exit 130.
start_stations "p8-$$" --auto-ready -- --auto-ready
"$bin/tbctl" --domain $domain --partition "p8-$$" --timeout 3 start 2> "$work/start3.err" & spid=$!
for _ in $(seq 100); do grep -q -- "-> running" "$work/right.log" && break; sleep 0.1; done
sleep 0.3
kill -INT $spid
wait $spid; rc=$?
stop_stations
check "tbctl start SIGINT: exit 130" [ $rc = 130 ]
check "tbctl start SIGINT: left stopped" grep -q "running -> stopping: stop command" "$work/left.log"
check "tbctl start SIGINT: right stopped" grep -q "running -> stopping: stop command" "$work/right.log"

# 9. Bad scenario file: exit 2 and file:line: field.
sed 's/control_rate_hz: 1000/control_rate_hz: 1050/' "$scenario" > "$work/bad.yaml"
sed -i "s#\.\./\.\./deploy#$src/deploy#g" "$work/bad.yaml"
"$bin/tb-master" --scenario "$work/bad.yaml" 2> "$work/bad.err"; rc=$?
check "bad file: exit 2" [ $rc = 2 ]
check "bad file: message" grep -q "bad.yaml:7: control_rate_hz: 1050 is not a multiple of 100" "$work/bad.err"
"$bin/tb-master" --scenario "$scenario" --run-id "has space" 2> "$work/bad.err"; rc=$?
check "bad run id: exit 2" [ $rc = 2 ]
"$bin/tb-master" --help > /dev/null; rc=$?
check "help: exit 0" [ $rc = 0 ]

exit $fail
