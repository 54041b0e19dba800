#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Lock-step gives the same samples on any machine: runs one scenario end to end twice (tb-master
# pacing both stations, docs/lockstep.md), the second time beside CPU-bound busy loops
# (tests/load-hog), and compares every recorded sample column except the wall-clock ones
# (t_mono_ns, t_real_ns, cycle_time_ns). Tolerance: none, bit for bit.
# Usage: test_same_samples.sh SRC_DIR BUILD_DIR OUT_DIR SCENARIO [HOG_PROCS]
set -euo pipefail
src=$1 build=$2 out=$3 scenario=$4 hogs=${5:-2}
rm -rf "$out"
mkdir -p "$out"
cols="run_id,side,seq,torque_meas_nm,speed_meas_rad_s,target_speed_rad_s,target_accel_rad_s2,\
torque_cmd_nm,dob_estimate_nm,distance_m,grade_rad,inclination_rad,road_torque_nm,wakeup_latency_ns"

run() { # $1: name, rest: prefix command
  local name=$1
  shift
  local t0
  t0=$(date +%s%N)
  if ! "$@" "$src/scripts/run-scenario" "$src/$scenario" --build "$build" --out "$out/$name" --quiet \
      > "$out/$name.log" 2>&1; then
    echo "FAIL: the $name run did not pass:"
    tail -n 30 "$out/$name.log"
    exit 1
  fi
  echo "$name run: $(( ($(date +%s%N) - t0) / 1000000 )) ms wall"
  # the run ids carry no time: one per run step of the scenario, numbered
  sqlite3 "$out/$name/run.db" "SELECT $cols FROM samples ORDER BY run_id, side, seq" \
    > "$out/$name.samples"
  echo "$name: $(wc -l < "$out/$name.samples") samples, md5 $(md5sum < "$out/$name.samples" | cut -c1-32)"
}

run idle
run loaded "$src/tests/load-hog" -n "$hogs" --
n=$(wc -l < "$out/idle.samples")
if [ "$n" -lt 1000 ]; then
  echo "FAIL: only $n samples recorded in the idle run"
  exit 1
fi
if ! cmp -s "$out/idle.samples" "$out/loaded.samples"; then
  echo "FAIL: the samples differ between the idle and the loaded run; first differences:"
  diff "$out/idle.samples" "$out/loaded.samples" | head -n 10
  exit 1
fi
echo "PASS: $n samples bit-identical, idle and beside $hogs busy loops"
