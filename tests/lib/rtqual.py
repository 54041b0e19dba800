#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# Real-time qualification for the tests of label realtime: the machine's bare
# clock_nanosleep loop (rt_baseline) measured before and beside a test, a skip (exit 77)
# with the figures where the machine cannot hold the rate, and the test's figures judged
# against the baseline's. One copy for the Python tests (import) and the shell tests (CLI).
"""Real-time qualification of a test (docs/testing.md, "Real-time tests").

Python:
    import rtqual
    rt = rtqual.Qualifier(rt_baseline_exe, "station_overruns", rate_hz=1000, priority=80)
    rt.precheck()          # 3 s alone; exits 77 with the figures if the rate is not held
    rt.start()             # rt_baseline beside the test, until stop()
    ...the test...
    rt.stop(cleanup)       # exits 77 (after cleanup()) if the rate was not held beside it
    ok, text = rt.within("left station overruns", n, "overruns")

Shell (each prints what it measured or judged; exit 77 = skip, 1 = failed, 2 = bad use):
    rtqual.py precheck --rt-baseline EXE --test NAME [--rate-hz R] [--priority P]
                       [--stop-count N]
    rtqual.py beside   --rt-baseline EXE --out FILE [--rate-hz R] [--priority P] -- CMD...
    rtqual.py judge    --baseline FILE --test NAME [--rc RC] [--own TEXT]
                       [--stop-count N] [--count LABEL=N[:KEY]]...
    rtqual.py allowed  --baseline FILE [--key KEY]

Qualification (the machine holds the rate) needs all of, for the bare loop:
  p99.9 wake-up latency <= 0.5 period       TB_RT_MAX_P999_PERIODS
  overruns <= 0.1 % of the periods          TB_RT_MAX_OVERRUN_PCT
  overruns in the worst second <= half the  TB_RT_MAX_OVERRUNS_1S
  station's overrun stop (10 a second: 5)   (--stop-count N, stop_count=N)
A test's count is allowed 2 x the baseline's matching count + 10 (FACTOR, PLUS).
"""
import argparse
import atexit
import ctypes
import json
import os
import signal
import subprocess
import sys

SKIP = 77  # ctest SKIP_RETURN_CODE of every realtime test

STOP_COUNT = 10  # the station's default overrun stop: 10 within 1 s (deploy/stations)


def thresholds(stop_count=STOP_COUNT):
    """The limits of qualification (why: docs/testing.md, "Real-time tests"); the
    environment variables override them, to look at a machine that fails them."""
    env = os.environ.get
    return {
        # A bare wake-up later than half a period, more often than 1 in 1000 cycles,
        # leaves a 1 kHz station cycle (tens of microseconds of work) too little of it.
        "max_p999_periods": float(env("TB_RT_MAX_P999_PERIODS", "0.5")),
        # 0.1 % is tb-report's default rate tolerance: a bare loop that misses more
        # periods than that cannot give the sample rate the report checks.
        "max_overrun_pct": float(env("TB_RT_MAX_OVERRUN_PCT", "0.1")),
        # Half the overrun stop of the test's station (stop_count within 1 s): the
        # machine alone must not come near stopping the station.
        "max_overruns_1s": int(env("TB_RT_MAX_OVERRUNS_1S", str(stop_count // 2))),
    }

FACTOR = 2.0  # the station, simulator or master beside the bare loop: two processes' worth
PLUS = 10     # counts of a few events apart on a machine that holds the rate
PRECHECK_S = 3.0
MAX_BESIDE_S = 1800.0  # rt_baseline ends by itself after this if nobody stops it

# Counts of the baseline a test's count can be judged against.
KEYS = {
    "overruns": "overruns (periods missed)",
    "late.0.1": "wake-ups later than 0.1 period",
    "late.0.25": "wake-ups later than 0.25 period",
    "late.0.5": "wake-ups later than 0.5 period",
}


def base_count(fig, key):
    if key.startswith("late."):
        return fig["late"][key[5:]]
    return fig[key]


def describe(fig):
    """One line of the baseline's figures."""
    lat = fig["latency_ns"]
    sched = fig["scheduling"] + (" %d" % fig["priority"] if fig["priority"] else "")
    return ("bare clock_nanosleep loop at %g Hz (%s), %.1f s: wake-up latency p50 %.0f us, "
            "p99 %.0f us, p99.9 %.0f us, max %.0f us; %d overruns (%.3f %% of %d periods, worst "
            "second %d); late > 0.1/0.25/0.5 period: %d/%d/%d"
            % (fig["rate_hz"], sched, fig["seconds"], lat["p50"] / 1e3, lat["p99"] / 1e3,
               lat["p999"] / 1e3, lat["max"] / 1e3, fig["overruns"], overrun_pct(fig),
               periods(fig), fig["overruns_max_1s"], fig["late"]["0.1"], fig["late"]["0.25"],
               fig["late"]["0.5"]))


def periods(fig):
    return fig["cycles"] + fig["overruns"]


def overrun_pct(fig):
    return 100.0 * fig["overruns"] / max(1, periods(fig))


def not_held(fig, thr=None):
    """The reasons the machine does not hold the rate (empty: it does)."""
    thr = thr or thresholds()
    why = []
    p999_limit = thr["max_p999_periods"] * fig["period_ns"]
    if fig["latency_ns"]["p999"] > p999_limit:
        why.append("p99.9 latency %.0f us > %.0f us (%g period)"
                   % (fig["latency_ns"]["p999"] / 1e3, p999_limit / 1e3, thr["max_p999_periods"]))
    if overrun_pct(fig) > thr["max_overrun_pct"]:
        why.append("%d overruns = %.3f %% > %g %% of the periods"
                   % (fig["overruns"], overrun_pct(fig), thr["max_overrun_pct"]))
    if fig["overruns_max_1s"] > thr["max_overruns_1s"]:
        why.append("worst second %d overruns > %d" % (fig["overruns_max_1s"], thr["max_overruns_1s"]))
    return why


def skip_line(test, fig, when, thr=None):
    return ("SKIP %s: the machine does not hold %g Hz (bare loop %s): %s"
            % (test, fig["rate_hz"], when, "; ".join(not_held(fig, thr))))


def allowed(fig, key="overruns", factor=FACTOR, plus=PLUS):
    return int(factor * base_count(fig, key) + plus)


def within(label, value, fig, key="overruns", factor=FACTOR, plus=PLUS):
    """(ok, text): value against factor x the baseline's count + plus; a failing text
    carries the baseline's figures."""
    limit = allowed(fig, key, factor, plus)
    ok = value <= limit
    text = ("%s %d %s %g x baseline %d (%s) + %d = %d"
            % (label, value, "<=" if ok else ">", factor, base_count(fig, key), KEYS[key], plus,
               limit))
    return ok, text if ok else text + "; baseline: " + describe(fig)


# Other work may use at most this fraction of the cores while the bare loop runs alone.
MAX_BUSY_CORES = float(os.environ.get("TB_RT_MAX_BUSY_CORES", "0.5"))


def cpu_busy():
    """/proc/stat's first line: (busy, total) jiffies of all cores."""
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    idle = v[3] + (v[4] if len(v) > 4 else 0)
    return sum(v) - idle, sum(v)


def cpu_busy_since(c0):
    """Cores busy since c0 (0 .. cpu_count)."""
    b1, t1 = cpu_busy()
    dt = max(1, t1 - c0[1])
    return (b1 - c0[0]) / dt * (os.cpu_count() or 1)


def run_baseline(exe, rate_hz, priority, seconds):
    """rt_baseline for a time, alone; its figures."""
    r = subprocess.run([exe, "--rate-hz", "%g" % rate_hz, "--priority", str(priority),
                        "--seconds", "%g" % seconds, "--json"], capture_output=True, text=True,
                       timeout=seconds + 30)
    if r.returncode != 0:
        raise RuntimeError("rt_baseline exit %d: %s" % (r.returncode, r.stderr.strip()))
    return json.loads(r.stdout)


def _die_with_parent():
    """In the child before exec: SIGTERM when the test process ends, however it ends."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass  # the MAX_BESIDE_S limit and the atexit hook still end it


class Beside:
    """rt_baseline running beside a test until stop(). A test that ends without stop()
    (an exception) still prints the figures at exit, so that its failure has them."""

    def __init__(self, exe, rate_hz=1000.0, priority=80):
        self.args = [exe, "--rate-hz", "%g" % rate_hz, "--priority", str(priority), "--seconds",
                     "%g" % MAX_BESIDE_S, "--json"]
        self.p = None

    def start(self):
        self.p = subprocess.Popen(self.args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                  text=True, preexec_fn=_die_with_parent)
        atexit.register(self._at_exit)

    def stop(self):
        """SIGTERM; the figures since start()."""
        atexit.unregister(self._at_exit)
        if self.p.poll() is None:
            self.p.send_signal(signal.SIGTERM)
        out, err = self.p.communicate(timeout=30)
        if self.p.returncode != 0 or not out.strip():
            raise RuntimeError("rt_baseline exit %d: %s" % (self.p.returncode, err.strip()))
        return json.loads(out)

    def _at_exit(self):
        try:
            print("baseline beside the test (stopped at exit): " + describe(self.stop()))
        except (RuntimeError, ValueError, subprocess.TimeoutExpired) as e:
            print("baseline beside the test: none (%s)" % e)
            self.p.kill()


class Qualifier:
    """A real-time test's baseline: before it, beside it, and its verdict."""

    def __init__(self, exe, test, rate_hz=1000.0, priority=80, stop_count=STOP_COUNT):
        """stop_count: the overrun stop (within 1 s) of the station the test runs."""
        self.exe, self.test, self.rate_hz, self.priority = exe, test, rate_hz, priority
        self.thr = thresholds(stop_count)
        self.beside = Beside(exe, rate_hz, priority)
        self.fig = None

    def precheck(self, cleanup=None):
        """PRECHECK_S of the bare loop alone: skip at once where the machine does not hold
        the rate (the test would take its full time to say nothing), or where other work
        kept the cores busy meanwhile: one bare loop then still wakes on time (busy cores do
        not sleep), but a test of several processes at normal priority competes with that
        work and cannot hold the rate (seen: benchsim_realtime beside two busy loops)."""
        c0 = cpu_busy()
        fig = run_baseline(self.exe, self.rate_hz, self.priority, PRECHECK_S)
        busy = cpu_busy_since(c0)
        print("baseline before the test: " + describe(fig) +
              "; cores busy with other work %.2f of %d" % (busy, os.cpu_count() or 1), flush=True)
        if not_held(fig, self.thr):
            self.skip(fig, "alone for %g s before the test" % PRECHECK_S, cleanup)
        if busy > MAX_BUSY_CORES * (os.cpu_count() or 1):
            if cleanup:
                cleanup()
            print("SKIP %s: the machine is busy: %.2f of %d cores in use by other work while "
                  "the bare loop ran %g s alone (limit %g of them); bare loop: %s"
                  % (self.test, busy, os.cpu_count() or 1, PRECHECK_S, MAX_BUSY_CORES,
                     describe(fig)), flush=True)
            sys.exit(SKIP)

    def start(self):
        self.beside.start()

    def stop(self, cleanup=None, own=None):
        """The figures beside the test; skips (after cleanup) where the rate was not held.
        own: the test's own outcome, printed with the skip."""
        self.fig = self.beside.stop()
        print("baseline beside the test: " + describe(self.fig), flush=True)
        if not_held(self.fig, self.thr):
            if own:
                print("the test's own result on this machine (not judged): " + own)
            self.skip(self.fig, "beside the test", cleanup)
        return self.fig

    def skip(self, fig, when, cleanup=None):
        if cleanup:
            cleanup()
        print(skip_line(self.test, fig, when, self.thr), flush=True)
        sys.exit(SKIP)

    def within(self, label, value, key="overruns", factor=FACTOR, plus=PLUS):
        return within(label, value, self.fig, key, factor, plus)


# ---- command line (shell tests) -------------------------------------------------------


def cmd_precheck(a):
    Qualifier(a.rt_baseline, a.test, a.rate_hz, a.priority, a.stop_count).precheck()
    return 0


def cmd_beside(a):
    if not a.command:
        print("rtqual beside: no command after --", file=sys.stderr)
        return 2
    b = Beside(a.rt_baseline, a.rate_hz, a.priority)
    b.start()
    try:
        rc = subprocess.call(a.command)
    finally:
        fig = b.stop()
        with open(a.out, "w") as f:
            json.dump(fig, f)
    print("baseline beside the test: " + describe(fig), flush=True)
    return rc


def cmd_judge(a):
    with open(a.baseline) as f:
        fig = json.load(f)
    own = "exit %d" % a.rc + (" (%s)" % a.own if a.own else "")
    results = []
    for c in a.count:
        label, _, rest = c.rpartition("=")
        value, _, key = rest.partition(":")
        key = key or "overruns"
        if not label or key not in KEYS or not value.isdigit():
            print("rtqual judge: --count %r: LABEL=N[:KEY], KEY one of %s" % (c, " ".join(KEYS)),
                  file=sys.stderr)
            return 2
        results.append(within(label, int(value), fig, key))
    thr = thresholds(a.stop_count)
    if not_held(fig, thr):
        print("the test's own result on this machine (not judged): %s; %s"
              % (own, "; ".join(t for _, t in results) or "no counts"))
        print(skip_line(a.test, fig, "beside the test", thr))
        return SKIP
    for ok, text in results:
        print(("ok   " if ok else "FAIL ") + text)
    if a.rc != 0:
        print("FAIL %s: the test itself failed (%s); baseline: %s" % (a.test, own, describe(fig)))
    return 0 if a.rc == 0 and all(ok for ok, _ in results) else 1


def cmd_allowed(a):
    with open(a.baseline) as f:
        print(allowed(json.load(f), a.key))
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(prog="rtqual.py", description=__doc__.splitlines()[0],
                                 epilog="Exit status: 0 held / passed, 1 failed, 2 bad use, "
                                        "77 the machine does not hold the rate (skip).")
    sub = ap.add_subparsers(dest="cmd", required=True)

    def loop_opts(p):
        p.add_argument("--rt-baseline", required=True, help="the rt_baseline program")
        p.add_argument("--rate-hz", type=float, default=1000.0, help="loop rate (1000)")
        p.add_argument("--priority", type=int, default=80,
                       help="SCHED_FIFO priority of the loop, 0 = normal (80)")

    def stop_opt(p):
        p.add_argument("--stop-count", type=int, default=STOP_COUNT,
                       help="the station's overrun stop within 1 s (%d)" % STOP_COUNT)

    p = sub.add_parser("precheck", help="the bare loop alone for %g s; 77 if not held" % PRECHECK_S)
    loop_opts(p)
    p.add_argument("--test", required=True, help="the test's name, for the skip line")
    stop_opt(p)
    p.set_defaults(fn=cmd_precheck)
    p = sub.add_parser("beside", help="the bare loop beside CMD; its figures to --out")
    loop_opts(p)
    p.add_argument("--out", required=True, help="JSON file for the baseline's figures")
    p.add_argument("command", nargs=argparse.REMAINDER, help="-- CMD [ARG...]")
    p.set_defaults(fn=cmd_beside)
    p = sub.add_parser("judge", help="skip (77) if not held, else counts against the baseline")
    p.add_argument("--baseline", required=True, help="figures written by beside")
    p.add_argument("--test", required=True, help="the test's name")
    p.add_argument("--rc", type=int, default=0, help="the test's own exit status (0)")
    p.add_argument("--own", default="", help="the test's own result in words, for the output")
    stop_opt(p)
    p.add_argument("--count", action="append", default=[],
                   help="LABEL=N[:KEY]: a count of the test against the baseline's KEY "
                        "(overruns, late.0.1, late.0.25, late.0.5; default overruns)")
    p.set_defaults(fn=cmd_judge)
    p = sub.add_parser("allowed", help="print the count allowed against the baseline's KEY")
    p.add_argument("--baseline", required=True)
    p.add_argument("--key", default="overruns", choices=sorted(KEYS))
    p.set_defaults(fn=cmd_allowed)
    a = ap.parse_args(argv)
    if getattr(a, "command", None) and a.command[0] == "--":
        a.command = a.command[1:]
    return a.fn(a)


if __name__ == "__main__":
    sys.exit(main())
