#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The truthful load error can fail (issue 14): the §5.2 load test end to end in lock-step on
# the nominal bench and on a copy whose torque meter reads 1 % high (gain_error 0.01, the
# station not told). The paper's form (T_meas against the station's own J_e·α + T_road)
# stays near 0 in both; the truth's (the true driving torque against J_e·α_true +
# T_road(true state)) is below 0.2 % on the nominal bench and 0.8..1.2 % on the other, and
# tb-report fails that run. The runs end at 14 s (the load window is 9..13 s).
# Usage: test_truth_gain.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1 build=$2
tmp=$(mktemp -d /tmp/tb-truth-gain-XXXXXX)
show() { # the logs of a failed run
  for n in nominal gain; do
    for f in master.log report.log; do
      [ -f "$tmp/out-$n/$f" ] && { echo "---- $n/$f"; tail -n 15 "$tmp/out-$n/$f"; }
    done
  done
}
trap 'rc=$?; [ $rc -eq 0 ] || show; rm -rf "$tmp"' EXIT

variant() { # name gain_error
  sed -e "s|torque_meter: {noise_sd_nm: 10.0, lsb_nm: 1.0}|torque_meter: {noise_sd_nm: 10.0, lsb_nm: 1.0, gain_error: $2}|" \
      -e "s|^name: .*|name: truth-$1|" "$src/deploy/benches/scenario-load-test.yaml" > "$tmp/bench-$1.yaml"
  grep -q "gain_error: $2" "$tmp/bench-$1.yaml" || { echo "FAIL: bench file not patched"; exit 1; }
  sed -e "s|^vehicle: .*|vehicle: $src/deploy/vehicles/tracked-30t.yaml|" \
      -e "s|^bench: .*|bench: $tmp/bench-$1.yaml|" -e "s|^name: .*|name: truth-$1|" \
      -e "s|duration_s: 30|duration_s: 14|" \
      "$src/deploy/scenarios/paper-5.2-load-test.yaml" > "$tmp/scn-$1.yaml"
  set +e
  "$src/scripts/run-scenario" "$tmp/scn-$1.yaml" --build "$build" --out "$tmp/out-$1" --quiet
  echo $? > "$tmp/rc-$1"
  set -e
}
variant nominal 0.0
variant gain 0.01

python3 - "$tmp" <<'PY'
import json, sys
tmp = sys.argv[1]
fails = 0
paper = {}
def check(ok, what):
    global fails
    print(("ok    " if ok else "FAIL  ") + what)
    fails += 0 if ok else 1
for name, lo, hi, want_rc in (("nominal", 0.0, 0.2, 0), ("gain", 0.8, 1.2, 1)):
    d = json.loads(open("%s/out-%s/report.json" % (tmp, name)).readline())
    t, lt = d["truth"], d["load_test"]
    check(t["status"] == "evaluated", "%s: truth evaluated (%s)" % (name, t.get("reason", "")))
    if t["status"] != "evaluated":
        continue
    paper[name] = 100.0 * abs(lt["deviation"])
    check(paper[name] < 0.3, "%s: paper-form load error %.4f %% below 0.3 %% (the station's "
          "own model forces T_meas = J_e α + T_road)" % (name, paper[name]))
    check(lo <= t["load_error_pct"] <= hi, "%s: truth.load_error_pct %.4f %% in %.1f..%.1f %%"
          % (name, t["load_error_pct"], lo, hi))
    check(abs(t["energy_error_pct"]) <= hi, "%s: truth energy error %.4f %% within %.1f %%"
          % (name, t["energy_error_pct"], hi))
    check(t["speed_error_rms_pct"] < 1.0, "%s: truth.speed_error_rms_pct %.4f %% below 1 %%"
          % (name, t["speed_error_rms_pct"]))
    rc = int(open("%s/rc-%s" % (tmp, name)).read())
    check(rc == want_rc, "%s: run-scenario exit %d (want %d)" % (name, rc, want_rc))
    check(d["pass"] == (want_rc == 0), "%s: report pass %s" % (name, d["pass"]))
if len(paper) == 2:
    check(abs(paper["gain"] - paper["nominal"]) < 0.05, "the meter's +1 %% does not show in the "
          "paper form: %.4f %% against %.4f %% nominal" % (paper["gain"], paper["nominal"]))
sys.exit(1 if fails else 0)
PY
