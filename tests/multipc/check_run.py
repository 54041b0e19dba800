#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# Checks of one multi-PC run (a folder written by mpc_run.sh) against docs/station.md and
# docs/recorder.md, and of two runs against each other.
"""Usage:
  check_run.py complete DIR
      every sample each station says it published (its status, samples_published) is in
      the recorder's database: seq 0..n-1 per side without a gap or a duplicate, the
      recorder's gaps table empty, the recorder stopped normally (0, 130 or 143)
  check_run.py same DIR_A DIR_B
      the samples of both runs equal in every column but the wall-clock ones (bit for bit),
      and the report's figures (tb-report --json: load_test, tracking) equal
  check_run.py end DIR SIDE STATE[,STATE...] FIRST [--master-fails TEXT]
      the station of SIDE ends in one of the STATEs (tbctl status at the end); its first
      alarm (earliest) is FIRST, or it has none when FIRST is '-' (any: '*'); an end in estop has
      ALARM_HEARTBEAT_LOST among its alarms (docs/station.md: a station whose partner on a
      two-sided lock-step bench stands still for about 4 s); every alarm is also in the
      recorder's alarms table; the simulator's drive of that side is not enabled at the
      end; with --master-fails, tb-master failed (exit 1) with TEXT in its failed step
Exit status 0 when every check holds, 1 otherwise (each failed check printed).
"""
import json
import os
import sqlite3
import sys

COLS = ("run_id,side,seq,torque_meas_nm,speed_meas_rad_s,target_speed_rad_s,target_accel_rad_s2,"
        "torque_cmd_nm,dob_estimate_nm,distance_m,grade_rad,inclination_rad,road_torque_nm,"
        "wakeup_latency_ns")
SIDES = {"left": 0, "right": 1}
FAILS = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        FAILS.append(what)
    return cond


def db(d):
    return sqlite3.connect("file:%s?mode=ro" % os.path.join(d, "run.db"), uri=True)


def status(d):
    with open(os.path.join(d, "status.json")) as f:
        return {s["side"]: s for s in json.load(f)["stations"]}


def complete(d):
    st = status(d)
    con = db(d)
    for side, k in SIDES.items():
        n_pub = st[side]["loop"]["samples_published"] if side in st else None
        n, lo, hi, distinct = con.execute(
            "SELECT count(*), min(seq), max(seq), count(DISTINCT seq) FROM samples WHERE side=?",
            (k,)).fetchone()
        check(n_pub is not None and n_pub > 0 and n == n_pub and distinct == n and lo == 0 and
              hi == n - 1,
              "%s: %s samples recorded, seq %s..%s, %s distinct; the station published %s"
              % (side, n, lo, hi, distinct, n_pub))
    gaps = con.execute("SELECT count(*) FROM gaps").fetchone()[0]
    check(gaps == 0, "recorder: %d gaps" % gaps)
    rc = int(open(os.path.join(d, "recorder.rc")).read())
    check(rc in (0, 130, 143), "recorder exit status %d (0, 130 or 143)" % rc)


def report_figures(d):
    with open(os.path.join(d, "report.json")) as f:
        r = json.load(f)
    return {k: r.get(k) for k in ("load_test", "tracking", "params")}


def same(a, b):
    q = "SELECT %s FROM samples ORDER BY run_id, side, seq" % COLS
    sa, sb = db(a).execute(q).fetchall(), db(b).execute(q).fetchall()
    first = next((i for i, (x, y) in enumerate(zip(sa, sb)) if x != y), None)
    check(len(sa) > 1000 and len(sa) == len(sb) and first is None,
          "samples of %s and %s: %d and %d rows, bit for bit equal%s"
          % (os.path.basename(a), os.path.basename(b), len(sa), len(sb),
             "" if first is None else " (first difference at row %d: %s / %s)"
             % (first, sa[first], sb[first])))
    fa, fb = report_figures(a), report_figures(b)
    lt = fa.get("load_test") or {}
    check(fa == fb and lt.get("pass") is True,
          "report figures equal: load-simulation error %s (%s against %s N·m), tracking rms "
          "%s rad/s, max %s rad/s; pass %s"
          % (lt.get("deviation"), lt.get("measured_torque_nm"), lt.get("theoretical_torque_nm"),
             (fa.get("tracking") or {}).get("rms_rad_s"),
             (fa.get("tracking") or {}).get("max_abs_rad_s"), lt.get("pass")))
    if fa != fb:
        for k in fa:
            if fa[k] != fb[k]:
                print("     %s: %s\n     %s: %s" % (a, fa[k], b, fb[k]))


def end(d, side, states, first, master_fails):
    st = status(d).get(side)
    if not check(st is not None and st.get("alive"), "%s station alive at the end" % side):
        return
    alarms = sorted(st["alarms"], key=lambda a: a["t_real_ns"])
    codes = [a["code"] for a in alarms]
    got_first = codes[0] if codes else "-"
    check(st["state"] in states.split(",") and first in (got_first, "*"),
          "%s station ends %s, alarms in order %s (wanted: %s, first %s)"
          % (side, st["state"], codes or "none", states.replace(",", " or "), first))
    if st["state"] == "estop":
        check("ALARM_HEARTBEAT_LOST" in codes,
              "%s: its e-stop is the lock-step heartbeat timeout (ALARM_HEARTBEAT_LOST)" % side)
    con = db(d)
    rec = {r[0] for r in con.execute("SELECT code FROM alarms WHERE side=?", (SIDES[side],))}
    names = {a["code"]: None for a in st["alarms"]}
    check(len(rec) == len(names), "%s: the recorder stored %d alarm(s), the station has %d"
          % (side, len(rec), len(names)))
    with open(os.path.join(d, "benchsim.json")) as f:
        drive = json.load(f)["sides"][side]["drive_state"]
    check(drive != "operation enabled", "%s drive at the end: %s (not enabled)" % (side, drive))
    if master_fails is not None:
        rc = int(open(os.path.join(d, "master.rc")).read())
        with open(os.path.join(d, "verdict.json")) as f:
            v = json.load(f)
        why = " / ".join(s.get("reason", "") for s in v.get("steps", [])
                         if s.get("result") == "fail")
        check(rc == 1 and master_fails in why,
              "tb-master exit %d, failed step: '%s' (wanted 1 and '%s')" % (rc, why, master_fails))


def main(argv):
    if len(argv) < 3 or argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(argv) > 1 and argv[1] in ("-h", "--help") else 2
    cmd = argv[1]
    if cmd == "complete" and len(argv) == 3:
        complete(argv[2])
    elif cmd == "same" and len(argv) == 4:
        same(argv[2], argv[3])
    elif cmd == "end" and len(argv) in (6, 8):
        mf = argv[7] if len(argv) == 8 and argv[6] == "--master-fails" else None
        end(argv[2], argv[3], argv[4], argv[5], mf)
    else:
        print(__doc__)
        return 2
    return 1 if FAILS else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
