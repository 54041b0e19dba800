# SPDX-License-Identifier: Apache-2.0
# Unknown enum values are refused with their number (issue 15 item 3): a participant that is
# not one of ours (wire_enum_hostile) sends road_load_model 7, a side mode 9 and a run
# command 9 to both real stations (on flywheel rigs, lock-step). Each station refuses each
# with PARAM_REJECTED naming the field and the number; before, Cyclone's deserializer dropped
# such a sample without a word and the station blamed "not received within 3 s".
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stationtest import Bench, SIDES, alarm, main  # noqa: E402

CASES_SENT = [
    ("params", "vehicle_params.road_load_model: 7 is not 0 (physical) or 1 (coastdown)"),
    ("mode", "run_control.side[%s].mode: 9 is not a known mode (0..3)"),
    ("command", "run_control.command: 9 is not a known command (0..5)"),
]


def case_unknown_enums(b):
    b.benchsim("deploy/benches/flywheel.yaml", {"left": "L"}, name="sim-left")
    b.benchsim("deploy/benches/flywheel.yaml", {"left": "R"}, name="sim-right", dds=False)
    b.station("left", "L")
    b.station("right", "R")
    st = b.wait_state(list(SIDES), ["idle"], 60)
    b.check(st is not None, "both stations up and idle")
    exe = os.path.join(os.path.dirname(b.bin), "tests", "wire_enum_hostile")
    seq = 100
    for what, text in CASES_SENT:
        seq += 1
        r = subprocess.run([exe, str(b.domain), b.partition, what, str(seq)], capture_output=True,
                           text=True, env=b.env, timeout=60)
        b.check(r.returncode == 0, "wire_enum_hostile %s %d sent (%s)" % (what, seq, r.stderr.strip()))
        want = {s: text % s if "%s" in text else text for s in SIDES}

        def refused(status):
            return all(want[s] in (b.side_status(s, status) or {}).get("message", "") for s in SIDES)
        st = b.wait_for("both stations refuse %s" % what, refused, 20)
        for s in SIDES:
            me = b.side_status(s, st or b.status()) or {}
            a = alarm(me, "ALARM_PARAM_REJECTED") or {}
            b.check(want[s] in me.get("message", "") and want[s] in a.get("text", ""),
                    "%s: %s refused: PARAM_REJECTED %r" % (s, what, a.get("text")))
            b.check(me.get("state") == "idle", "%s: stays idle (%s)" % (s, me.get("state")))
        for s in SIDES:
            b.check(want[s] in b.log("station-" + s), "%s: the refusal is logged" % s)


if __name__ == "__main__":
    sys.exit(main({"unknown-enums": case_unknown_enums}))
