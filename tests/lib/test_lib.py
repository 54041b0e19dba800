#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# The test helpers' own logic on made-up figures: rtqual's limits, allowances and exit
# codes (0 / 1 / 77 / 2), and ctest_junit's summary lines from a made-up JUnit file.
"""Usage: test_lib.py"""
import json
import os
import subprocess
import sys
import tempfile

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import rtqual  # noqa: E402

FAILS = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        FAILS.append(what)


def fig(p999_us=100, overruns=0, worst=0, cycles=10000, late=(0, 0, 0, 0)):
    """A baseline at 1 kHz, as rt_baseline --json prints it."""
    return {"rate_hz": 1000, "period_ns": 1000000, "seconds": cycles / 1000.0, "cycles": cycles,
            "overruns": overruns, "overruns_max_1s": worst,
            "late": dict(zip(("0.1", "0.25", "0.5", "1"), late)),
            "latency_ns": {"p50": 20000, "p99": 50000, "p999": int(p999_us * 1000),
                           "max": 900000},
            "cpu_fraction": 0.02, "scheduling": "SCHED_FIFO", "priority": 80,
            "stopped_by": "SIGTERM"}


def test_limits():
    for k in ("TB_RT_MAX_P999_PERIODS", "TB_RT_MAX_OVERRUN_PCT", "TB_RT_MAX_OVERRUNS_1S"):
        os.environ.pop(k, None)
    check(rtqual.not_held(fig()) == [], "a quiet machine holds the rate")
    check(rtqual.not_held(fig(p999_us=500)) == [], "p99.9 at 0.5 period holds (the limit is <=)")
    why = rtqual.not_held(fig(p999_us=501))
    check(len(why) == 1 and "p99.9" in why[0], "p99.9 above 0.5 period does not: %s" % why)
    check(rtqual.not_held(fig(overruns=10, cycles=9990)) == [], "0.1 % of the periods overrun holds")
    why = rtqual.not_held(fig(overruns=11, cycles=9989))
    check(len(why) == 1 and "overruns" in why[0], "above 0.1 %% does not: %s" % why)
    check(rtqual.not_held(fig(worst=5)) == [], "5 overruns in the worst second hold (stop 10)")
    why = rtqual.not_held(fig(worst=6))
    check(len(why) == 1 and "worst second" in why[0], "6 do not: %s" % why)
    check(rtqual.not_held(fig(worst=32), rtqual.thresholds(64)) == [],
          "32 hold for a station that stops at 64")
    os.environ["TB_RT_MAX_P999_PERIODS"] = "3"
    check(rtqual.not_held(fig(p999_us=2900)) == [], "TB_RT_MAX_P999_PERIODS overrides the limit")
    del os.environ["TB_RT_MAX_P999_PERIODS"]


def test_within():
    f = fig(overruns=7, late=(40, 20, 9, 7))
    check(rtqual.allowed(f) == 24, "allowed: 2 x 7 overruns + 10 = 24")
    ok, text = rtqual.within("x", 24, f)
    check(ok and "24 <= 2 x baseline 7" in text, "24 passes: " + text)
    ok, text = rtqual.within("x", 25, f)
    check(not ok and "baseline: bare clock_nanosleep loop" in text,
          "25 fails, with the baseline's figures: " + text)
    ok, text = rtqual.within("x", 50, f, "late.0.25")
    check(ok and "50 <= 2 x baseline 20" in text, "against late.0.25: " + text)


def rtqual_cli(*args):
    r = subprocess.run([sys.executable, os.path.join(HERE, "rtqual.py")] + list(args),
                       capture_output=True, text=True, timeout=60)
    return r.returncode, r.stdout + r.stderr


def test_judge(work):
    path = os.path.join(work, "base.json")
    with open(path, "w") as f:
        json.dump(fig(overruns=7), f)
    rc, out = rtqual_cli("judge", "--baseline", path, "--test", "t", "--count", "left=24")
    check(rc == 0 and "ok   left 24" in out, "judge: within the allowance, exit 0 (%d)" % rc)
    rc, out = rtqual_cli("judge", "--baseline", path, "--test", "t", "--count", "left=25")
    check(rc == 1 and "FAIL left 25" in out, "judge: above it, exit 1 (%d)" % rc)
    rc, out = rtqual_cli("judge", "--baseline", path, "--test", "t", "--rc", "1")
    check(rc == 1 and "the test itself failed" in out and "baseline:" in out,
          "judge: the test's own failure, exit 1 with the baseline (%d)" % rc)
    with open(path, "w") as f:
        json.dump(fig(overruns=40, worst=30), f)
    rc, out = rtqual_cli("judge", "--baseline", path, "--test", "t", "--rc", "1", "--count",
                         "left=500")
    check(rc == 77 and "SKIP t: the machine does not hold 1000 Hz" in out
          and "not judged" in out, "judge: a machine that does not hold the rate, exit 77 (%d)"
          % rc)
    for bad in ("left=3:bad", "left=x", "=3"):
        rc, out = rtqual_cli("judge", "--baseline", path, "--test", "t", "--count", bad)
        check(rc == 2 and "LABEL=N[:KEY]" in out, "judge: --count %s is bad use, exit 2 (%d)"
              % (bad, rc))
    rc, out = rtqual_cli("allowed", "--baseline", path)
    check(rc == 0 and out.strip() == "90", "allowed: 2 x 40 + 10 = 90 (%r)" % out.strip())


def test_junit(work):
    path = os.path.join(work, "j.xml")
    with open(path, "w") as f:
        f.write("""<?xml version="1.0" encoding="UTF-8"?>
<testsuite name="x" tests="4" failures="1" disabled="0" skipped="1" time="1">
 <testcase name="a" status="run"><system-out>fine</system-out></testcase>
 <testcase name="b" status="fail"><failure message=""/><system-out>[ RUN ] x
[   LINE   ] --- b.c:12: error: Failure!
 1 FAILED TEST(S)</system-out></testcase>
 <testcase name="c" status="notrun"><skipped message="SKIP_RETURN_CODE=77"/>
  <system-out>baseline: ...
SKIP c: the machine does not hold 1000 Hz</system-out></testcase>
 <testcase name="d" status="fail"><failure message="Timeout"/><system-out>ok   one
FAIL two is not three</system-out></testcase>
</testsuite>
""")
    exe = os.path.join(HERE, "ctest_junit.py")
    r = subprocess.run([sys.executable, exe, "stage", path, "8"], capture_output=True, text=True)
    out = r.stdout
    check(r.returncode == 1 and out.startswith("stage: 4 tests, 2 failed, 1 skipped"),
          "junit: counts, exit 1 (%d: %r)" % (r.returncode, out.splitlines()[:1]))
    check("FAILED  b (Failed): [ LINE ] --- b.c:12: error: Failure!" in out,
          "junit: a cmocka failure with its error line")
    check("FAILED  d (Timeout): FAIL two is not three" in out, "junit: a timeout with its FAIL line")
    check("skipped c: SKIP c: the machine does not hold 1000 Hz" in out, "junit: the skip line")
    r = subprocess.run([sys.executable, exe, "stage", os.path.join(work, "none.xml"), "8"],
                       capture_output=True, text=True)
    check(r.returncode == 1 and "no results (ctest exit 8" in r.stdout,
          "junit: no file is a failed stage (%r)" % r.stdout.strip())


def main():
    work = tempfile.mkdtemp(prefix="tb-test-lib-")
    test_limits()
    test_within()
    test_judge(work)
    test_junit(work)
    print("%d check(s) failed" % len(FAILS) if FAILS else "all checks passed")
    return 1 if FAILS else 0


if __name__ == "__main__":
    sys.exit(main())
