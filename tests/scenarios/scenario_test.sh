#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# One paper scenario end to end for ctest: scripts/run-scenario into a fresh results folder,
# then, with --max-load-error-pct, the load test of the recorded run against that limit.
#
#   scenario_test.sh SRC BUILD OUT SCENARIO [--max-load-error-pct P] [--realtime TEST]
#                    [run-scenario options]
#
# The folder is emptied first: the run ids repeat from one ctest run to the next and the
# recorder keeps the first row of a (run id, side, seq) (INSERT OR IGNORE), so an old
# run.db would have the report judge the previous run's samples.
#
# --realtime TEST (a real-time run, label realtime; TEST names it in the skip line): the
# machine is qualified by tests/lib/rtqual.py with BUILD/tests/rt_baseline at the scenario's
# control rate and the stations' SCHED_FIFO 80, alone for 3 s and then beside the run. Exit
# 77 (skipped) with the loop's figures where the machine does not hold the rate; otherwise
# each station's overruns and the report's sample count are judged against the loop's
# overruns (docs/testing.md, "Real-time tests").
set -euo pipefail
usage="usage: $0 SRC BUILD OUT SCENARIO [--max-load-error-pct P] [--realtime TEST] [...]"
[ $# -ge 4 ] || { echo "$usage" >&2; exit 2; }
src=$1 build=$2 out=$3 scenario=$4
shift 4
max_load="" rt_test=""
while [ $# -gt 0 ]; do
  case "$1" in
    --max-load-error-pct) max_load=$2; shift 2 ;;
    --realtime) rt_test=$2; shift 2 ;;
    *) break ;;
  esac
done
rtqual=(python3 "$src/tests/lib/rtqual.py")
rate=$(sed -n 's/^control_rate_hz:[[:space:]]*\([0-9.]*\).*/\1/p' "$scenario" | head -1)
rate=${rate:-1000}
loop=(--rt-baseline "$build/tests/rt_baseline" --rate-hz "$rate" --priority 80)
# The stations' overrun stop (within 1 s), from the --station file given to run-scenario
# (10, deploy/stations/station.yaml, without one): the machine alone may take half of it.
station_file=$src/deploy/stations/station.yaml
args=("$@")
for ((i = 0; i + 1 < ${#args[@]}; i++)); do
  [ "${args[i]}" != --station ] || station_file=${args[i + 1]}
done
stop_count=$(sed -n 's/^[[:space:]]*overrun_stop_count:[[:space:]]*\([0-9]*\).*/\1/p' \
  "$station_file" 2>/dev/null | head -1)
stop=(--stop-count "${stop_count:-10}")

rm -rf "$out"
if [ -z "$rt_test" ]; then
  "$src/scripts/run-scenario" "$scenario" --build "$build" --out "$out" --quiet "$@"
else
  rc=0
  "${rtqual[@]}" precheck "${loop[@]}" "${stop[@]}" --test "$rt_test" || exit $?
  mkdir -p "$out"
  # The periods a station misses are samples missing from the run: the report's count is
  # judged below, against the loop's overruns, instead of run-scenario's fixed tolerance.
  "${rtqual[@]}" beside "${loop[@]}" --out "$out/baseline.json" -- \
    "$src/scripts/run-scenario" "$scenario" --build "$build" --out "$out" --quiet "$@" \
    --report-opt --max-rate-error-pct=100 || rc=$?
fi
[ -n "$max_load" ] || [ -n "$rt_test" ] || exit 0

report=() overruns=()
if [ -n "$rt_test" ]; then
  # Each station's overruns over its life (the status carries its running count).
  while read -r side n; do
    overruns+=(--count "$side station overruns=$n")
  done < <(python3 -c 'import sqlite3,sys
for side, n in sqlite3.connect(sys.argv[1]).execute("SELECT side, MAX(overruns) FROM status "
                                                     "WHERE side IN (0, 1) GROUP BY side"):
    print(("left", "right")[side], n or 0)' "$out/run.db" 2>/dev/null || true)
  # The sample count's tolerance: tb-report's 0.1 % of the clock-rate difference, plus the
  # overruns the loop's figures allow, as a share of the recorded run's span x rate (the
  # shorter side's; the scenario's duration_s where nothing was recorded).
  allowed=$("${rtqual[@]}" allowed --baseline "$out/baseline.json")
  dur=$(python3 -c 'import sqlite3,sys
r = sqlite3.connect(sys.argv[1]).execute("SELECT MIN(s) FROM (SELECT (MAX(t_mono_ns) - "
                                         "MIN(t_mono_ns)) * 1e-9 AS s FROM samples GROUP BY side)")
s = r.fetchone()[0]
print("%.3f" % s if s else "")' "$out/run.db" 2>/dev/null || true)
  [ -n "$dur" ] || dur=$(sed -n 's/^[[:space:]]*duration_s:[[:space:]]*\([0-9.]*\).*/\1/p' "$scenario" | head -1)
  pct=$(python3 -c 'import sys
a, d, r = map(float, sys.argv[1:4])
print("%.4f" % (0.1 + 100 * a / max(1.0, d * r)))' "$allowed" "${dur:-30}" "$rate")
  echo "sample count tolerance: 0.1 % + $allowed overruns allowed by the loop's figures" \
    "in $dur s = $pct %"
  report=(--max-rate-error-pct "$pct")
fi

if [ -n "$max_load" ] && [ -f "$out/verdict.json" ]; then
  # The master names the run it ran (one load-test run per scenario).
  run=$(python3 -c 'import json,sys
print(next(s["run_id"] for s in json.load(open(sys.argv[1]))["steps"] if s.get("run_id")))' \
    "$out/verdict.json") || run=""
  if [ -n "$run" ]; then
    "$build/bin/tb-report" --db "$out/run.db" --run "$run" --scenario "$scenario" \
      --analysis load_test --max-load-error-pct "$max_load" ${report[@]+"${report[@]}"} || rc=$?
  else
    echo "scenario_test: $out/verdict.json names no run" >&2
    rc=1
  fi
elif [ -n "$max_load" ]; then
  echo "scenario_test: no $out/verdict.json (run-scenario exit ${rc:-?})" >&2
  rc=1
fi
if [ -n "$rt_test" ]; then
  # The master's verdict in words, for the judge's output (the step that failed and why).
  own=$(python3 -c 'import json,sys
v = json.load(open(sys.argv[1]))
print("master: %s%s" % (v.get("verdict"), "".join("; %s: %s" % (s["name"], s.get("reason"))
      for s in v.get("steps", []) if s.get("result") == "fail")))' "$out/verdict.json" 2>/dev/null) ||
    own="master: no verdict"
  "${rtqual[@]}" judge --baseline "$out/baseline.json" --test "$rt_test" --rc "$rc" \
    "${stop[@]}" --own "$own" ${overruns[@]+"${overruns[@]}"}
  exit $?
fi
exit "${rc:-0}"
