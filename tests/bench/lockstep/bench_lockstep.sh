#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Whole-bench lock-step speed: the paper's §5.2 load test end to end (simulator, both
# stations, recorder, master; docs/lockstep.md), once on an idle machine and once beside two
# busy loops (tests/load-hog), as station time over wall time of the run (from the samples'
# own CLOCK_MONOTONIC stamps). Beside it, the same machine's bare udpbus round trip between
# two processes (bench_can), the floor of one lock-step cycle: the run's cycle time is
# printed as a multiple of it. Figures, not pass/fail (label bench); the goals (issue 12):
# 20x idle, 5x beside the busy loops.
# Usage: bench_lockstep.sh SRC_DIR BUILD_DIR [OUT_DIR]
set -euo pipefail
src=$(cd "$1" && pwd) build=$(cd "$2" && pwd) out=${3:-$build/bench-lockstep}
rm -rf "$out"
mkdir -p "$out"
scenario=$src/deploy/scenarios/paper-5.2-load-test.yaml

rtt=$("$build/bench/bench_can" --iterations 20000 --json | python3 -c \
  'import json,sys; print(json.load(sys.stdin)["rtt_us"]["p50"])')
echo "bare udpbus round trip (bench_can, 20000 round trips): p50 $rtt us"

one() { # $1 name, rest: prefix command
  local name=$1
  shift
  "$@" "$src/scripts/run-scenario" "$scenario" --build "$build" --out "$out/$name" --quiet \
    > "$out/$name.log" 2>&1 || { echo "$name: the run failed, see $out/$name.log"; return 1; }
  sqlite3 "$out/$name/run.db" "SELECT count(*), (max(t_mono_ns) - min(t_mono_ns)) * 1e-9 FROM samples
                               WHERE side = 0" | python3 -c '
import sys
name, rtt = sys.argv[1], float(sys.argv[2])
n, wall = sys.stdin.read().strip().split("|")
n, wall = int(n), float(wall)
station = n / 1000.0
cycle_us = wall / n * 1e6
print("%-8s %6d cycles: %.2f s station time in %.2f s wall: %.1fx real time, %.1f us a cycle "
      "(%.1fx the bare round trip)" % (name, n, station, wall, station / wall, cycle_us, cycle_us / rtt))
' "$name" "$rtt"
}

one idle
one loaded "$src/tests/load-hog" -n 2 --
