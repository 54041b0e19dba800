#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The electrical-inertia calibration through the whole system (paper §4.3): tb-benchsim on the
# back-to-back rig, both tb-station processes over the userspace CAN buses, tb-recorder and
# tb-master run deploy/scenarios/calib-electrical-2227.yaml in lock-step (the right station
# simulates 2227.84 kg m^2, the left drives two torques, one run each); then tb-calib analyse
# applies eq. 47 to the recording: J_s within the project's 0.3 % (measured: -0.003 %).
#
#   test_calib_scenario.sh SRC BUILD OUT
set -euo pipefail
[ $# -eq 3 ] || { echo "usage: $0 SRC BUILD OUT" >&2; exit 2; }
src=$1 build=$2 out=$3
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$out"
scenario=$src/deploy/scenarios/calib-electrical-2227.yaml
"$src/scripts/run-scenario" "$scenario" --build "$build" --out "$out" --quiet \
  || fail "run-scenario (logs in $out)"
grep -q "no report: section" "$out/report.txt" || fail "run-scenario should skip tb-report here"
runs=$(python3 -c 'import json,sys
print(" ".join("--run " + s["run_id"] for s in json.load(open(sys.argv[1]))["steps"] if s.get("run_id")))' \
  "$out/verdict.json")
[ "$(echo $runs | wc -w)" = 4 ] || fail "expected two runs in the verdict: $runs"
# shellcheck disable=SC2086  # two --run ID pairs
"$build/bin/tb-calib" analyse --db "$out/run.db" $runs --window-rpm 100:150 \
  --reference-kgm2 2227.84 --max-dev-pct 0.3 --json > "$out/analyse.json" \
  || fail "tb-calib analyse: exit $? ($(cat "$out/analyse.json"))"
python3 - "$out/analyse.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["pass"] and abs(d["deviation_pct"]) <= 0.3, d
print("calibration scenario: J_s %.2f kg m^2 for 2227.84 (%+.3f %%)" % (d["inertia_kgm2"], d["deviation_pct"]))
PY
