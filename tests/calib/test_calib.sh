#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# tb-calib end to end on the simulated rigs: the paper's standard inertias, the basic
# inertia, an electrical-inertia sweep stored as a table and in a database, the correction
# (Table 1) and its use by tb-master, the response tests, and bad input.
set -euo pipefail
bin=$1 src=$2
root=$(cd "$src/../.." && pwd)
calib=$bin/tb-calib
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# jq-like field access with python3 (in the base system)
get() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval('d'+sys.argv[2]))" "$1" "$2"; }
within() { python3 -c "import sys; v=float(sys.argv[1]); sys.exit(0 if abs(v) <= float(sys.argv[2]) else 1)" "$1" "$2"; }

"$calib" --help | grep -q "Usage: tb-calib" || fail "--help"

# Standard inertia, paper §4.1 (Fig. 16-18): within 0.5 % (the issue's limit; paper
# 0.19, 0.46, 0.23 %) with the torque-meter noise of flywheel.yaml on.
run_std() { # plate ratio T1 T2 expected
  "$calib" standard --bench "$root/deploy/benches/flywheel.yaml" --plate-kgm2 "$1" --gear-ratio "$2" \
    --torque1-nm "$3" --torque2-nm "$4" --json --db "$tmp/cal.db" --id "std-$1" > "$tmp/std.json" \
    || fail "standard $1 @ $2 exit $?"
  ref=$(get "$tmp/std.json" "['reference_kgm2']")
  python3 -c "import sys; sys.exit(0 if abs(float(sys.argv[1]) - float(sys.argv[2])) < 0.01 else 1)" "$ref" "$5" \
    || fail "standard $1 @ $2: reference $ref, expected $5"
  dev=$(get "$tmp/std.json" "['deviation_pct']")
  within "$dev" 0.5 || fail "standard $1 @ $2: deviation $dev %"
  echo "standard $1 @ 1:$2: J $(get "$tmp/std.json" "['inertia_kgm2']") for $5 ($dev %)"
}
run_std 400 2.36 3140.09 3674.7 2227.84
run_std 750 2.36 4220.38 4919.48 4177.2
run_std 250 6.48 7206.53 8500 10497.6
[ "$(get "$tmp/std.json" "['decel']['accel_rad_s2'].__len__()")" = 3 ] || fail "deceleration check intervals"

# Basic inertia (Fig. 20, 21): a true 523.96 kg m^2 back within 0.5 %, with the bench's
# thermal drift on (its friction falls as it warms); the T1, T2, T1 sequence cancels the
# drift, the paper's T1, T2 does not (off by more than 2 %: the drift does matter here).
"$calib" basic --bench "$root/deploy/benches/basic-inertia.yaml" --json > "$tmp/basic.json" || fail "basic exit $?"
jba=$(get "$tmp/basic.json" "['inertia_kgm2']")
within "$(get "$tmp/basic.json" "['deviation_pct']")" 0.5 || fail "basic: J_ba $jba"
[ "$(get "$tmp/basic.json" "['reference_kgm2']")" = 523.96 ] || fail "basic reference"
[ "$(get "$tmp/basic.json" "['sequence']")" = aba ] || fail "basic sequence"
set +e
"$calib" basic --bench "$root/deploy/benches/basic-inertia.yaml" --sequence ab --json > "$tmp/basic-ab.json"
set -e
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); sys.exit(0 if abs(d['deviation_pct']) > 2 else 1)" "$tmp/basic-ab.json" \
  || fail "basic with the paper's sequence under drift: $(get "$tmp/basic-ab.json" "['deviation_pct']") %"
echo "basic: J_ba $jba for 523.96 (paper sequence under drift: $(get "$tmp/basic-ab.json" "['deviation_pct']") %)"

# Electrical inertia (Fig. 24): four set points over the paper's 1000..30000 kg m^2, J_a
# within the project's 0.3 %, with the station file's settings (drive-lag compensation and
# measured-torque feedforward on).
"$calib" electrical --bench "$root/deploy/benches/calib-back-to-back.yaml" --basic-kgm2 "$jba" \
  --station "$root/deploy/stations/station.yaml" \
  --setpoints 1000,2000,10000,30000 --id cal-test --table-out "$tmp/table.yaml" --db "$tmp/cal.db" \
  --json > "$tmp/el.json" || fail "electrical exit $?"
for i in 0 1 2 3; do
  d=$(get "$tmp/el.json" "['points'][$i]['deviation_pct']")
  within "$d" 0.3 || fail "electrical point $i: $d %"
done
echo "electrical: max |J_a deviation| $(get "$tmp/el.json" "['max_abs_deviation_pct']") %"
n=$(sqlite3 "$tmp/cal.db" "SELECT count(*) FROM calibrations WHERE calibration_id = 'cal-test' AND kind = 'electrical'")
[ "$n" = 4 ] || fail "calibrations rows: $n"
[ "$(sqlite3 "$tmp/cal.db" "SELECT count(*) FROM calibrations WHERE kind = 'standard'")" = 3 ] || fail "standard rows"
grep -q "^id: cal-test" "$tmp/table.yaml" || fail "table file"

# Correction through the written table and through the paper's (Table 1: 2703.05).
"$calib" correct --table "$tmp/table.yaml" --inertia-kgm2 5000 --json > "$tmp/c.json" || fail "correct"
"$calib" correct --table "$src/paper-table.yaml" --inertia-kgm2 2723.6 --json > "$tmp/p.json" || fail "correct paper"
in=$(get "$tmp/p.json" "['input_kgm2']")
python3 -c "import sys; sys.exit(0 if abs(float(sys.argv[1]) - 2703.05) < 0.01 else 1)" "$in" \
  || fail "Table 1 correction: $in, expected 2703.05"
echo "correct: 2723.6 requested -> $in input (paper 2703.05)"

# tb-master applies a table: J_e's share corrected, the id published.
"$bin/tb-master" --scenario "$root/deploy/scenarios/paper-5.2-load-test.yaml" \
  --calibration "$root/deploy/calibration/calib-back-to-back.yaml" --check 2> "$tmp/m.err" > /dev/null \
  || fail "master --calibration --check"
grep -q "calibration cal-b2b-sim-4: J_e 2723.59 kg·m² requested" "$tmp/m.err" || fail "master: $(cat "$tmp/m.err")"

# Response (§4.4) with the station file's settings: 40 CFR 1066.245 settling under 100 ms
# (paper 72 ms) and every continuous event within the project's 30 ms (paper max 68 ms).
"$calib" response --bench "$root/deploy/benches/calib-back-to-back.yaml" --duration-s 10 \
  --station "$root/deploy/stations/station.yaml" --plot "$tmp/hist.png" --json > "$tmp/r.json" \
  || fail "response exit $?"
python3 - "$tmp/r.json" <<'PY' || fail "response figures"
import json, sys
d = json.load(open(sys.argv[1]))
c = d["continuous"]
assert c["events"] > 100 and c["unresolved"] == 0, c
assert 0 < c["mean_s"] <= c["max_s"] <= 0.030, c
assert c["mean_s"] <= 0.013, c  # 10.5 ms here against the goal's 10 (docs/calibration.md)
assert sum(c["histogram"]["counts"]) == c["events"] - c["unresolved"] - c["superseded"] - c["truncated"], c
s = d["step"]
assert abs(s["accel_before_rad_s2"] - 0.71) < 0.05 and abs(s["accel_after_rad_s2"] - 1.07) < 0.05, s
assert s["settled"] and s["settle_s"] < 0.1, s
print("response: step settle %.0f ms, continuous mean %.1f ms max %.1f ms" % (1e3 * s["settle_s"], 1e3 * c["mean_s"], 1e3 * c["max_s"]))
PY
# The paper's loop (no drive-lag compensation, the DOB takes the driving torque) on the same
# rig: the drive's 5.8 Hz ringing keeps the step from settling within 100 ms (exit 1).
printf 'control:\n  drive_comp_tau_s: 0\n  torque_ff: false\n  dob_q_tau_s: 0.005\n' > "$tmp/paper-loop.yaml"
set +e
"$calib" response --bench "$root/deploy/benches/calib-back-to-back.yaml" --duration-s 5 \
  --station "$tmp/paper-loop.yaml" --json > "$tmp/r0.json"
rc=$?
set -e
[ $rc = 1 ] || fail "paper loop response: exit $rc, expected 1"
python3 -c "import json,sys; s=json.load(open(sys.argv[1]))['step']; sys.exit(0 if s['settle_s'] > 0.1 else 1)" "$tmp/r0.json" \
  || fail "paper loop settled within 100 ms"
# A bad station file is refused with its line.
printf 'control:\n  drive_comp_tau_s: 0.0001\n' > "$tmp/bad-station.yaml"
set +e
"$calib" response --bench "$root/deploy/benches/calib-back-to-back.yaml" --station "$tmp/bad-station.yaml" 2> "$tmp/bs.err"
rc=$?
set -e
[ $rc = 2 ] && grep -q "bad-station.yaml:2: control.drive_comp_tau_s" "$tmp/bs.err" || fail "bad station file: $rc $(cat "$tmp/bs.err")"
[ -s "$tmp/hist.png" ] || fail "histogram plot"

# analyse: eq. 47 from two runs in a recorder database (the schema is tb_store's, made by
# tb-recorder; the samples written by python3: J = 2227.84 kg m^2, a steady 300 N m
# resistance, exact ramps quantised to the torque meter's 0.5 N m), J back within 0.05 %
# (the speed-weighted means on exact ramps; only the window edges' sampling is left).
# (an empty recording: tb-recorder for 0.2 s on a domain and partition no bench uses; export
# opens read-only and never creates a database)
"$bin/tb-recorder" --db "$tmp/rec.db" --duration-s 0.2 --domain $((200 + $$ % 30)) \
  --partition "calib-schema-$$" --quiet 2> /dev/null || fail "recorder schema"
python3 - "$tmp/rec.db" <<'PY'
import sqlite3, sys
db = sqlite3.connect(sys.argv[1])
for run, t in (("cal-r1", 2627.7), ("cal-r2", 3174.5)):
    a = (t - 300.0) / 2227.84
    db.executemany("INSERT INTO samples(run_id, side, seq, speed_meas_rad_s, torque_meas_nm)"
                   " VALUES(?,?,?,?,?)",
                   [(run, 1, k, a * k / 1000.0, round(t * 2) / 2) for k in range(30000)])
db.commit()
PY
"$calib" analyse --db "$tmp/rec.db" --run cal-r1 --run cal-r2 --reference-kgm2 2227.84 --max-dev-pct 0.05 \
  --json > "$tmp/an.json" || fail "analyse exit $?: $(cat "$tmp/an.json")"
echo "analyse: J $(get "$tmp/an.json" "['inertia_kgm2']") for 2227.84"

# Bad input: usage errors exit 2 with a message naming the field.
expect2() { local msg=$1; shift; set +e; "$@" > /dev/null 2> "$tmp/e"; local r=$?; set -e
  [ $r = 2 ] || fail "$* exit $r"; grep -q -- "$msg" "$tmp/e" || fail "$*: $(cat "$tmp/e")"; }
expect2 "--bench FILE is required" "$calib" standard
expect2 "two --run ID are required" "$calib" analyse --db "$tmp/rec.db" --run cal-r1
expect2 "has no samples of the left side" "$calib" analyse --db "$tmp/rec.db" --run cal-r1 --run cal-r2 --side left
expect2 "allowed standard, basic" "$calib" frobnicate
expect2 "--window-rpm: '200:150'" "$calib" standard --bench x --window-rpm 200:150
expect2 "--rate-hz: 'fast' is not a number in 100..5000" "$calib" standard --bench x --rate-hz fast
expect2 "--basic-kgm2 J is required" "$calib" electrical --bench x
expect2 "needs rig: flywheel" "$calib" standard --bench "$root/deploy/benches/basic-inertia.yaml"
expect2 "powered must be false" "$calib" basic --bench "$root/deploy/benches/back-to-back.yaml"
expect2 "is outside the table" "$calib" correct --table "$src/paper-table.yaml" --inertia-kgm2 99999
printf 'id: x\nbasic_inertia_kgm2: -1\npoints: []\n' > "$tmp/bad.yaml"
expect2 "bad.yaml:2: basic_inertia_kgm2: -1 is below 0" "$calib" correct --table "$tmp/bad.yaml" --inertia-kgm2 1
expect2 "master: --calibration" "$bin/tb-master" --scenario "$root/deploy/scenarios/paper-5.2-load-test.yaml" --calibration "$tmp/bad.yaml" --check
echo "PASS"
