# SPDX-License-Identifier: Apache-2.0
# Helpers for the load-station integration tests: start tb-benchsim, tb-station, tb-recorder
# and tb-master as processes on a DDS domain, partition and udpbus names of the test's own,
# poll tbctl status with a deadline, and read the recorder's database.
import json
import os
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time
import zlib

SIDES = ("left", "right")


class Bench:
    """One test's processes. Every name is derived from the case and the pid, so that
    tests run in parallel (ctest -j) without sharing a bus, partition or file."""

    def __init__(self, bin_dir, src, case):
        self.bin, self.src, self.case = bin_dir, src, case
        self.tag = "st%s%d" % (case.replace("-", "")[:8], os.getpid())
        # A domain of its own as far as 1..230 allow; the partition is unique anyway.
        self.domain = 1 + (zlib.crc32(self.tag.encode()) % 230)
        self.partition = "tbst-%s-%d" % (case, os.getpid())
        self.work = tempfile.mkdtemp(prefix="tb-station-%s-" % case)
        self.env = dict(os.environ)
        self.env["CYCLONEDDS_URI"] = "file://%s/deploy/cyclonedds/loopback.xml" % src
        self.procs = {}
        self.fails = []
        self.db = os.path.join(self.work, "run.db")

    # ---- processes ------------------------------------------------------------------------

    def dds(self):
        return ["--domain", str(self.domain), "--partition", self.partition]

    def bus(self, name):
        return "udpbus:%s%s" % (self.tag, name)

    def spawn(self, name, args, stdout=None):
        log = open(os.path.join(self.work, name + ".log"), "w")
        p = subprocess.Popen(args, stdout=stdout or log, stderr=log, env=self.env, text=True)
        self.procs[name] = p
        return p

    def benchsim(self, bench, buses, *extra, name="benchsim", dds=True, clock="lockstep"):
        """buses: {"left": "L", ...} -> --bus left=udpbus:<tag>L."""
        args = [os.path.join(self.bin, "tb-benchsim"), "--bench", self.path(bench), "--clock", clock,
                "--quiet", "--json"]
        for side, b in buses.items():
            args += ["--bus", "%s=%s" % (side, self.bus(b))]
        args += self.dds() if dds else ["--no-dds"]
        args += list(extra)
        return self.spawn(name, args, stdout=subprocess.PIPE)

    def station(self, side, bus, *extra, config="deploy/stations/station.yaml", clock="lockstep",
                name=None, rt=False):
        """rt: let the station ask for mlockall and SCHED_FIFO (real-time cases; a warning
        where not permitted), as run-scenario does; lock-step cases run without."""
        args = [os.path.join(self.bin, "tb-station"), "--side", side, "--can", self.bus(bus),
                "--clock", clock] + ([] if rt else ["--no-rt"])
        if config:
            args += ["--config", self.path(config)]
        args += self.dds() + list(extra)
        return self.spawn(name or "station-" + side, args)

    def standin(self, side, rate_hz=1000):
        """tests/master's stand-in station for a side without a bench (real-time cases)."""
        exe = os.path.join(os.path.dirname(self.bin), "tests", "standin_station")
        return self.spawn("standin-" + side, [exe, "--side", side, "--rate", str(int(rate_hz))]
                          + self.dds())

    def recorder(self):
        return self.spawn("recorder", [os.path.join(self.bin, "tb-recorder"), "--db", self.db,
                                       "--quiet"] + self.dds())

    def master(self, scenario, run_id=None, name="master", judge_record=True):
        """The record is part of the run where this bench started a recorder; the cases
        that run without one say so to tb-master (--no-record), and so do the cases that
        lose samples at the station on purpose (judge_record=False: their gap is the
        station's fault under test; tests/recorder judges the record)."""
        args = [os.path.join(self.bin, "tb-master"), "--scenario", self.path(scenario), "--json",
                "--discover-s", "10", "--run-id", run_id or self.case[:20]] + self.dds()
        if "recorder" not in self.procs or not judge_record:
            args.append("--no-record")
        return self.spawn(name, args, stdout=subprocess.PIPE)

    def verdict(self, p, timeout=150):
        out, _ = p.communicate(timeout=timeout)
        try:
            return p.returncode, json.loads(out)
        except ValueError:
            return p.returncode, {}

    def stop(self, name, sig=signal.SIGTERM, timeout=20):
        """Signal one process and wait for it; returns (exit code, stdout or None)."""
        p = self.procs.pop(name)
        if p.poll() is None:
            p.send_signal(sig)
        try:
            out, _ = p.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            p.kill()
            out, _ = p.communicate()
        return p.returncode, out

    def benchsim_summary(self, name="benchsim"):
        rc, out = self.stop(name)
        try:
            return json.loads(out or "{}")
        except ValueError:
            return {}

    def cleanup(self):
        for name in list(self.procs):
            self.stop(name, timeout=10)

    def path(self, rel):
        return rel if os.path.isabs(rel) else os.path.join(self.src, rel)

    def log(self, name):
        with open(os.path.join(self.work, name + ".log")) as f:
            return f.read()

    def write(self, name, text):
        p = os.path.join(self.work, name)
        with open(p, "w") as f:
            f.write(text)
        return p

    # ---- what the stations report ---------------------------------------------------------

    def status(self, timeout_s=1.0):
        """tbctl status --json, or {} when it printed nothing usable."""
        r = subprocess.run([os.path.join(self.bin, "tbctl"), "--timeout", str(timeout_s)] + self.dds()
                           + ["status", "--json"], capture_output=True, text=True, env=self.env,
                           timeout=30)
        try:
            return json.loads(r.stdout)
        except ValueError:
            return {}

    def side_status(self, side, st=None):
        st = st if st is not None else self.status()
        for s in st.get("stations", []):
            if s["side"] == side and s.get("alive"):
                return s
        return None

    def wait_for(self, what, pred, deadline_s=30.0):
        """Poll tbctl status until pred(status) holds; returns the status or None."""
        end = time.monotonic() + deadline_s
        while time.monotonic() < end:
            st = self.status()
            if st and pred(st):
                return st
            time.sleep(0.1)
        print("timed out waiting for " + what)
        return None

    def wait_state(self, sides, states, deadline_s=30.0):
        def ok(st):
            return all((self.side_status(s, st) or {}).get("state") in states for s in sides)
        return self.wait_for("%s in %s" % (",".join(sides), "/".join(states)), ok, deadline_s)

    def query(self, sql, args=()):
        con = sqlite3.connect(self.db, timeout=10)
        try:
            return con.execute(sql, args).fetchall()
        finally:
            con.close()

    def wait_rows(self, sql, args=(), n=1, deadline_s=15.0):
        """Wait until the recorder has committed what sql counts (first column) >= n."""
        end = time.monotonic() + deadline_s
        while time.monotonic() < end:
            try:
                if self.query(sql, args)[0][0] >= n:
                    return True
            except sqlite3.Error:
                pass
            time.sleep(0.2)
        return False

    # ---- results --------------------------------------------------------------------------

    def check(self, cond, what):
        print(("ok   " if cond else "FAIL ") + what, flush=True)
        if not cond:
            self.fails.append(what)
        return cond

    def finish(self):
        self.cleanup()
        if self.fails:
            for name in sorted(os.listdir(self.work)):
                if name.endswith(".log"):
                    print("---- %s (last lines)" % name)
                    print("\n".join(self.log(name[:-4]).splitlines()[-15:]))
            print("%d check(s) failed; logs in %s" % (len(self.fails), self.work))
            return 1
        print("all checks passed")
        return 0


def alarm(station, code):
    """The alarm with this code (e.g. "ALARM_OVERSPEED") in a station's status, or None."""
    for a in (station or {}).get("alarms", []):
        if a["code"] == code:
            return a
    return None


def linear_fit(xs, ys):
    """Least-squares slope and mean of ys."""
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx, my


def main(cases):
    bin_dir, src, case = sys.argv[1:4]
    if case not in cases:
        print("unknown case %s; cases: %s" % (case, " ".join(sorted(cases))))
        return 2
    b = Bench(bin_dir, src, case)
    try:
        cases[case](b)
    except Exception as e:  # an unexpected error is a failed test, with the logs
        b.check(False, "exception: %r" % e)
    return b.finish()
