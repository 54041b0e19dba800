#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# Station latency benchmark: a bare clock_nanosleep loop (rt_baseline) as the machine's
# baseline, then tb-station in real time against tb-benchsim for the same time; prints
# wake-up latency, cycle time, overruns and CPU use side by side with the ratio.
"""Usage: bench_station.py --build DIR --src DIR [--seconds S] [--rate-hz HZ] [--json]

Runs, one after the other and for the same time (default 600 s):
  1. rt_baseline: a periodic clock_nanosleep(TIMER_ABSTIME) loop at the rate, mlockall and
     SCHED_FIFO 80 where permitted (tests/bench/rt_baseline.c);
  2. tb-station --side left --clock realtime (deploy/stations/station.yaml: the same RT
     settings) on the flywheel rig of tb-benchsim --clock realtime, in torque mode at
     500 N·m (the flywheel settles near 20 rad/s, below the rated 60), run by tb-master;
     the right side is tests/master's stand-in station. tb-recorder stores every sample;
     wake-up latency and cycle time come from the left station's samples, overruns from its
     status, CPU use from /proc/PID/stat over the run.
The ratio station / baseline is the figure that counts on a noisy VM.
"""
import argparse
import json
import os
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time


def quantiles(values, qs):
    v = sorted(values)
    n = len(v)
    return {q: v[min(n - 1, max(0, int(round(q * (n - 1)))))] for q in qs} if n else {}


def cpu_seconds(pid):
    """utime + stime of a process, in seconds."""
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def status(args, env, dds):
    r = subprocess.run([os.path.join(args.build, "bin", "tbctl"), "--timeout", "1"] + dds
                       + ["status", "--json"], capture_output=True, text=True, env=env, timeout=30)
    try:
        return {s["side"]: s for s in json.loads(r.stdout).get("stations", [])}
    except ValueError:
        return {}


def run_station(args, work):
    env = dict(os.environ)
    env["CYCLONEDDS_URI"] = "file://%s/deploy/cyclonedds/loopback.xml" % args.src
    pid = os.getpid()
    dds = ["--domain", str(1 + pid % 230), "--partition", "tb-bench-%d" % pid]
    bus = "udpbus:tbbench%d" % pid
    db = os.path.join(work, "bench.db")
    scenario = os.path.join(work, "bench.yaml")
    with open(scenario, "w") as f:
        f.write("""name: station-bench
vehicle: %s/deploy/vehicles/tracked-30t.yaml
control_rate_hz: %d
profiles:
  flat: {segments: [{length_m: 10000, grade_deg: 0}]}
steps:
  - {kind: configure}
  - {kind: wait_ready}
  - kind: run
    name: bench
    mode: torque
    torque_setpoint_nm: 500
    duration_s: %g
    criteria: {min_sample_fraction: 0, max_alarm_severity: controlled_stop,
               max_missing_samples: 100000000}
  - {kind: stop}
""" % (args.src, args.rate_hz, args.seconds))
    procs = []

    def spawn(name, cmd, stdout=None):
        log = open(os.path.join(work, name + ".log"), "w")
        p = subprocess.Popen(cmd, stdout=stdout or log, stderr=log, env=env, text=True)
        procs.append(p)
        return p

    b = os.path.join(args.build, "bin")
    try:
        spawn("recorder", [os.path.join(b, "tb-recorder"), "--db", db, "--quiet"] + dds)
        spawn("benchsim", [os.path.join(b, "tb-benchsim"), "--bench",
                           os.path.join(args.src, "deploy/benches/flywheel.yaml"), "--bus",
                           "left=" + bus, "--clock", "realtime", "--rate-hz", str(args.rate_hz),
                           "--no-dds", "--quiet"])
        time.sleep(0.3)  # the simulator's bus is open before the station resets the nodes
        st = spawn("station", [os.path.join(b, "tb-station"), "--side", "left", "--can", bus,
                               "--clock", "realtime", "--rate-hz", str(args.rate_hz), "--config",
                               os.path.join(args.src, "deploy/stations/station.yaml")] + dds)
        spawn("standin", [os.path.join(args.build, "tests", "standin_station"), "--side", "right",
                          "--rate", str(int(args.rate_hz))] + dds)
        master = spawn("master", [os.path.join(b, "tb-master"), "--scenario", scenario, "--json",
                                  "--run-id", "bench", "--discover-s", "10"] + dds,
                       stdout=subprocess.PIPE)
        # CPU use over the run: from the first RUNNING status to the master's stop.
        end = time.monotonic() + 60
        while time.monotonic() < end and status(args, env, dds).get("left", {}).get("state") != "running":
            if master.poll() is not None:
                break
            time.sleep(0.05)
        cpu0, t0 = cpu_seconds(st.pid), time.monotonic()
        out, _ = master.communicate(timeout=2 * args.seconds + 120)
        cpu1, t1 = cpu_seconds(st.pid), time.monotonic()
        s = status(args, env, dds).get("left", {})
        time.sleep(1.0)  # the recorder commits its last batch (100 ms interval)
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
    try:
        verdict = json.loads(out)
    except ValueError:
        verdict = {}
    con = sqlite3.connect(db)
    rows = con.execute("SELECT wakeup_latency_ns, cycle_time_ns FROM samples WHERE side = 0 AND "
                       "run_id = 'bench-r1'").fetchall()
    con.close()
    qs = (0.5, 0.99, 0.999)
    lat = quantiles([r[0] for r in rows], qs)
    cyc = quantiles([r[1] for r in rows], qs)
    loop = s.get("loop", {})
    return {
        "verdict": verdict.get("verdict"),
        "samples": len(rows),
        "cycles": loop.get("cycles"),
        "overruns": loop.get("overruns"),
        "alarms": [(a["code"], a["severity"]) for a in s.get("alarms", [])],
        "latency_ns": {"p50": lat.get(0.5), "p99": lat.get(0.99), "p999": lat.get(0.999),
                       "max": max((r[0] for r in rows), default=None)},
        "cycle_time_ns": {"p50": cyc.get(0.5), "p99": cyc.get(0.99), "p999": cyc.get(0.999),
                          "max": max((r[1] for r in rows), default=None)},
        "cpu_fraction": (cpu1 - cpu0) / (t1 - t0) if t1 > t0 else None,
        "logs": work,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", required=True, help="build folder (bin/, tests/)")
    ap.add_argument("--src", required=True, help="source folder (deploy/)")
    ap.add_argument("--seconds", type=float, default=600.0, help="each part's length (600)")
    ap.add_argument("--rate-hz", type=float, default=1000.0, help="control rate (1000)")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = ap.parse_args()
    if not (args.seconds > 0 and 100 <= args.rate_hz <= 5000):
        ap.error("--seconds > 0 and --rate-hz 100..5000")
    # Absolute from here on: the scenario file written to a temporary folder names the
    # vehicle by path (resolved from that folder), and CYCLONEDDS_URI is a file:// URL.
    args.build, args.src = os.path.abspath(args.build), os.path.abspath(args.src)
    for what, path in (("--build", os.path.join(args.build, "bin", "tb-station")),
                       ("--src", os.path.join(args.src, "deploy", "vehicles", "tracked-30t.yaml"))):
        if not os.path.exists(path):
            ap.error("%s: %s does not exist" % (what, path))
    work = tempfile.mkdtemp(prefix="tb-bench-station-")
    r = subprocess.run([os.path.join(args.build, "tests", "rt_baseline"), "--seconds",
                        str(args.seconds), "--rate-hz", str(args.rate_hz), "--json"],
                       capture_output=True, text=True, timeout=args.seconds + 60)
    if r.returncode != 0:
        print("bench_station: rt_baseline failed: " + r.stderr, file=sys.stderr)
        return 1
    base = json.loads(r.stdout)
    base["warnings"] = r.stderr.strip()
    stn = run_station(args, work)
    result = {"seconds": args.seconds, "rate_hz": args.rate_hz, "baseline": base, "station": stn,
              "load_average": os.getloadavg()}
    if args.json:
        print(json.dumps(result, indent=1))
    else:
        def us(v):
            return "%9.1f" % (v / 1000.0) if v is not None else "      n/a"

        def ratio(a, b):
            return "%7.2f" % (a / b) if a is not None and b else "    n/a"

        print("station benchmark: %g s at %g Hz each; load average %.2f %.2f %.2f"
              % ((args.seconds, args.rate_hz) + tuple(result["load_average"])))
        if base["warnings"]:
            print("baseline: " + base["warnings"].replace("\n", " "))
        print("%-22s %12s %12s %8s" % ("", "baseline", "station", "ratio"))
        bl, sl = base["latency_ns"], stn["latency_ns"]
        for k, name in (("p50", "p50"), ("p99", "p99"), ("p999", "p99.9"), ("max", "max")):
            print("%-22s %9s us %9s us %s" % ("wake-up latency " + name, us(bl[k]), us(sl[k]),
                                             ratio(sl[k], bl[k])))
        c = stn["cycle_time_ns"]
        print("%-22s %12s %9s us" % ("cycle time p50", "-", us(c["p50"])))
        print("%-22s %12s %9s us" % ("cycle time p99.9", "-", us(c["p999"])))
        print("%-22s %12s %9s us" % ("cycle time max", "-", us(c["max"])))
        print("%-22s %12s %12s" % ("overruns", base["overruns"], stn["overruns"]))
        print("%-22s %11.2f%% %11s" % ("CPU use", 100 * base["cpu_fraction"],
                                       "%.2f%%" % (100 * stn["cpu_fraction"]) if stn["cpu_fraction"] is not None else "n/a"))
        print("station: %d samples (%.1f s) of %s cycles, run verdict %s, alarms %s; logs in %s"
              % (stn["samples"], stn["samples"] / args.rate_hz, stn["cycles"], stn["verdict"],
                 stn["alarms"] or "none", stn["logs"]))
        if stn["samples"] < 0.99 * args.seconds * args.rate_hz:
            print("station: the run ended early (the station stops itself after 10 overruns "
                  "within 1 s, or samples were lost: see the alarms)")
    # A benchmark gives figures; it fails only when the station gave none.
    return 0 if stn["samples"] > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
