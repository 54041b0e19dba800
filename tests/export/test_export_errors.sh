#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# tb-recorder export's errors (issue 17): a mistyped database fails with exit 2 and a message
# naming it, and no file is created; --db and --table are required; an unknown table lists
# the allowed ones; a table this database does not have says why; every table exports.
set -uo pipefail
bin=$1 fixture=$2
work=$(mktemp -d /tmp/tb-export-XXXXXX)
trap 'rm -rf "$work"' EXIT
fail=0
check() { # check WANT_RC PATTERN CMD...: exit status and a pattern in stderr
  local want=$1 pat=$2; shift 2
  "$@" > "$work/out" 2> "$work/err"; local rc=$?
  if [ "$rc" != "$want" ] || ! grep -q -- "$pat" "$work/err"; then
    echo "FAIL: '$*': exit $rc (want $want), stderr: $(cat "$work/err")"; fail=1
  else
    echo "ok: exit $rc: $(head -c 160 "$work/err")"
  fi
}
rec="$bin/tb-recorder"
check 2 "typo.db: No such file" "$rec" export --db "$work/typo.db" --table samples
[ -e "$work/typo.db" ] && { echo "FAIL: export created $work/typo.db"; fail=1; }
check 2 "--db is required" "$rec" export --table samples
echo "not a database" > "$work/text.db"
check 2 "not a trackbench recorder database" "$rec" export --db "$work/text.db" --table samples

"$fixture" "$work/run.db" run-1 500 || { echo "FAIL: fixture"; exit 1; }
check 2 "--table is required" "$rec" export --db "$work/run.db"
check 2 "allowed: samples, status" "$rec" export --db "$work/run.db" --table nope
"$fixture" "$work/real.db" run-2 100 no-truth || { echo "FAIL: fixture"; exit 1; }
check 2 "no simulator_truth" "$rec" export --db "$work/real.db" --table simulator_truth
# Every table and view of the run, with its row count (the fixture's: 500 samples a side,
# status at 10 Hz, one alarm, START and STOP, one vehicle, one profile, no calibration, the
# truth at 100 Hz: 50 rows in the run, the one received before its START left out).
for tv in samples:1000 status:10 alarms:1 gaps:0 run_control:2 runs:1 vehicle_params:1 \
          slope_profiles:1 calibrations:0 simulator_truth:50 samples_named:1000 status_named:10 alarms_named:1 \
          gaps_named:0 run_control_named:2; do
  t=${tv%%:*} want=${tv##*:}
  if ! "$rec" export --db "$work/run.db" --table "$t" --run run-1 --out "$work/$t.csv" 2> "$work/err"; then
    echo "FAIL: export $t: $(cat "$work/err")"; fail=1; continue
  fi
  got=$(( $(wc -l < "$work/$t.csv") - 1 ))
  [ "$got" = "$want" ] || { echo "FAIL: $t: $got rows, want $want"; fail=1; }
done
head -2 "$work/status_named.csv" | cut -c1-80
grep -q "^left,running,road_load," "$work/status_named.csv" || { echo "FAIL: status names"; fail=1; }
[ $fail = 0 ] && echo "export errors and tables: all as expected"
exit $fail
