# SPDX-License-Identifier: Apache-2.0
# One scenario end to end across the namespaces of netns.sh, in the order scripts/run-scenario
# uses on one host: the recorder and tbctl on `control`, the simulator on `bench`, a
# station on `left` and on `right`, the master on `control`; then the stations are stopped
# (each waits for the recorder's acknowledgement of its samples), the recorder, the rest.
# Sourced after netns.sh. Needs BIN (build/bin), SRC (the source tree).
#
# mpc_run NAME SCENARIO [HOOK]: results in $MPC_WORK/NAME/ (run.db, verdict.json, the logs,
# master.rc). HOOK, when given, is a command run in the background once the master has
# the stations RUNNING (it finds the state in $MPC_WORK/NAME/master.log); the faults.
# benchsim.json is the simulator's summary at exit (the drives' state).
# Every PC gets CYCLONEDDS_URI=deploy/cyclonedds/multi-pc.xml and TB_BENCH_IF=bench0.

mpc_in() { # PC COMMAND...: the command on that PC with the bench's environment; in a
  # subshell: ( mpc_in PC ... ) or mpc_in PC ... & (it execs)
  local ns pc=$1
  ns=$(mpc_ns "$1")
  shift
  # exec: run in the background, $! is then the program itself (ip netns exec and env
  # exec too), so that a signal to $! reaches it.
  local sec=()
  [ -z "${MPC_SEC:-}" ] || sec=(TB_SECURITY_DIR="$MPC_SEC/$pc")
  exec ip netns exec "$ns" env CYCLONEDDS_URI="file://$SRC/deploy/cyclonedds/multi-pc.xml" \
    TB_BENCH_IF=bench0 "${sec[@]}" "$@"
}

mpc_stamp() { echo "$(date +%s.%N) $2" >> "$1/times"; }

# DDS Security as on a real bench: each PC gets the bench's CA certificates and governance
# and only the identities of the programs it runs (docs/deployment.md), from the bench set
# in TB_SECURITY_DIR (the build's, tests/CMakeLists.txt). Sets MPC_SEC; nothing when
# TB_INSECURE is set or there is no set.
mpc_security() { # WORKDIR
  local dir=${TB_SECURITY_DIR:-} pc id ids
  if [ -n "${TB_INSECURE:-}" ] && [ "${TB_INSECURE}" != 0 ]; then return 0; fi
  [ -n "$dir" ] && [ -f "$dir/governance.p7s" ] || return 0
  MPC_SEC=$1/security
  for pc in $MPC_PCS; do
    mkdir -p "$MPC_SEC/$pc/identities"
    cp -r "$dir/ca" "$dir/governance.p7s" "$MPC_SEC/$pc/"
    case $pc in
      bench) ids=simulator ;; left) ids=station-left ;; right) ids=station-right ;;
      control) ids="master recorder operator" ;;
    esac
    for id in $ids; do cp -r "$dir/identities/$id" "$MPC_SEC/$pc/identities/"; done
  done
}

# Every program of the run was secured: none printed Security's OFF warning or a refusal.
mpc_secured() { # RUN_DIR
  ! grep -l "DDS Security is OFF\|DDS Security refused\|DDS Security:" "$1"/*.log 2>/dev/null
}

mpc_run() {
  local name=$1 scenario=$2 hook=${3:-}
  local out="$MPC_WORK/$name" dir bench_rel bench rate run_id
  mkdir -p "$out"
  dir=$(dirname "$scenario")
  bench_rel=$(sed -n 's/^bench:[[:space:]]*\([^#[:space:]]*\).*/\1/p' "$scenario" | head -1)
  case "$bench_rel" in /*) bench=$bench_rel ;; *) bench=$dir/$bench_rel ;; esac
  rate=$(sed -n 's/^control_rate_hz:[[:space:]]*\([0-9.]*\).*/\1/p' "$scenario" | head -1)
  rate=${rate:-1000}
  run_id=$(sed -n 's/^name:[[:space:]]*\([^#[:space:]]*\).*/\1/p' "$scenario" | head -1)
  run_id=${run_id:0:20} # as scripts/run-scenario names the run
  local domain=$((1 + $$ % 200)) part="mpc-$$-$name"
  # One bus name per side; each end opens it on its own CAN link.
  local bus_l="mpc$$l" bus_r="mpc$$r"
  local pids=() stations=() rec sim hook_pid=""

  mpc_in control "$BIN/tb-recorder" --db "$out/run.db" --domain $domain --partition "$part" \
    --quiet > "$out/recorder.log" 2>&1 &
  rec=$!
  mpc_in bench "$BIN/tb-benchsim" --bench "$bench" --bus "left=udpbus:$bus_l@tbcanl" \
    --bus "right=udpbus:$bus_r@tbcanr" --clock lockstep --rate-hz "$rate" --domain $domain \
    --partition "$part" --quiet --json > "$out/benchsim.json" 2> "$out/benchsim.log" &
  sim=$!
  for side in left right; do
    local bus=$bus_l
    [ $side = right ] && bus=$bus_r
    mpc_in $side "$BIN/tb-station" --side $side --config "$SRC/deploy/stations/station.yaml" \
      --can "udpbus:$bus@tbcan0" --clock lockstep --rate-hz "$rate" --domain $domain \
      --partition "$part" --no-rt > "$out/station-$side.log" 2>&1 &
    stations+=($!)
  done
  if [ -n "$hook" ]; then
    MPC_OUT=$out MPC_DOMAIN=$domain MPC_PART=$part bash -c "$hook" > "$out/hook.log" 2>&1 &
    hook_pid=$!
  fi
  set +e
  (mpc_in control "$BIN/tb-master" --scenario "$scenario" --domain $domain --partition "$part" \
    --run-id "$run_id" --json > "$out/verdict.json" 2> "$out/master.log")
  echo $? > "$out/master.rc"
  [ -z "$hook_pid" ] || wait "$hook_pid"
  echo $? > "$out/hook.rc"
  # The stations' and the recorder's view at the end, before anything is stopped.
  (mpc_in control "$BIN/tbctl" status --json --domain $domain --partition "$part" \
    > "$out/status.json" 2> "$out/tbctl.log")
  mpc_stamp "$out" "master done"
  kill -TERM "${stations[@]}" 2>/dev/null
  for p in "${stations[@]}"; do wait "$p"; done
  mpc_stamp "$out" "stations stopped"
  kill -TERM "$rec" 2>/dev/null
  wait "$rec"
  echo $? > "$out/recorder.rc"
  mpc_stamp "$out" "recorder stopped"
  kill -TERM "$sim" 2>/dev/null
  wait "$sim"
  mpc_stamp "$out" "simulator stopped"
  set -e
}

# The recorded samples, every column but the wall-clock ones (t_mono_ns, t_real_ns,
# cycle_time_ns), as tests/lockstep compares them.
MPC_COLS="run_id,side,seq,torque_meas_nm,speed_meas_rad_s,target_speed_rad_s,target_accel_rad_s2,\
torque_cmd_nm,dob_estimate_nm,distance_m,grade_rad,inclination_rad,road_torque_nm,wakeup_latency_ns"
mpc_samples() { sqlite3 "$1" "SELECT $MPC_COLS FROM samples ORDER BY run_id, side, seq"; }
