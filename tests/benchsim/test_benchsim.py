#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# tb-benchsim as a process with tb-bsim-master processes on the udpbus: start-up, determinism,
# every fault as the master sees it, real-time phase hold.
"""Usage: test_benchsim.py BIN_DIR TEST_BIN_DIR SOURCE_DIR CASE

CASE: startup | determinism | dds-truth | silent-node | frame-drop | frame-delay | stuck-sensor |
      torque-spike | drive-fault | bus-off | realtime | bad-input
"""
import json
import os
import signal
import struct
import subprocess
import sys
import tempfile
import time

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "lib"))
import rtqual  # noqa: E402  (tests/lib: real-time qualification)

BIN, TBIN, SRC, CASE = sys.argv[1:5]
SIM = os.path.join(BIN, "tb-benchsim")
MASTER = os.path.join(TBIN, "tb-bsim-master")
BENCHES = os.path.join(SRC, "deploy", "benches")
TMP = tempfile.mkdtemp(prefix="bsim-" + CASE + "-")
FAILS = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        FAILS.append(what)


def bus(tag):
    # a unique udpbus name per test and run, so that tests run in parallel
    return "udpbus:bsim-%s-%d" % (tag, os.getpid())


def start_sim(bench, buses, *extra):
    args = [SIM, "--bench", os.path.join(BENCHES, bench), "--no-dds", "--json", "--quiet"]
    for side, spec in buses.items():
        args += ["--bus", "%s=%s" % (side, spec)]
    args += list(extra)
    p = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(0.3)  # let it open its buses before a master sends its NMT reset
    return p


def stop_sim(p):
    p.send_signal(signal.SIGTERM)
    out, err = p.communicate(timeout=20)
    check(p.returncode == 0, "tb-benchsim exits 0 on SIGTERM (got %s: %s)" % (p.returncode, err.strip()))
    return json.loads(out)


def master(spec, *extra, log=None):
    args = [MASTER, "--bus", spec, "--json"] + list(extra)
    if log:
        args += ["--log", log]
    return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def master_result(p):
    out, err = p.communicate(timeout=120)
    check(p.returncode == 0, "master exits 0 (got %s: %s)" % (p.returncode, err.strip()))
    return json.loads(out) if out.strip() else {}


def run_one(bench, master_args, sim_args=(), tag="x"):
    spec = bus(tag)
    sim = start_sim(bench, {"left": spec}, *sim_args)
    log = os.path.join(TMP, tag + ".log")
    m = master_result(master(spec, *master_args, log=log))
    s = stop_sim(sim)
    return m, s, read_log(log)


def read_log(path):
    """[(k, cob_id, bytes)] of every TPDO1 / EMCY the master logged."""
    rows = []
    with open(path) as f:
        for line in f:
            w = line.split()
            rows.append((int(w[0]), int(w[1], 16), bytes(int(x, 16) for x in w[2:])))
    return rows


def sensor_values(rows, sensor=6):
    """[(k, torque N*m, speed rad/s)] from the sensor TPDO1 (1e-3 N*m, 1e-4 rad/s)."""
    out = []
    for k, cob, data in rows:
        if cob == 0x180 + sensor:
            tq, sp = struct.unpack("<ii", data)
            out.append((k, tq * 1e-3, sp * 1e-4))
    return out


def case_startup():
    # Flywheel rig (paper Fig. 14), constant 10 kN*m from rest, 2000 periods at 1 kHz.
    m, s, rows = run_one("flywheel.yaml", ["--periods", "2000", "--torque-nm", "10000"], tag="su")
    check(m.get("running") and m["faults"] == 0, "master running, no fault flags: %s" % m)
    check(m["drive_state"] == "operation enabled", "drive enabled")
    check(m["drive_pdos"] == 2000 and m["sensor_pdos"] == 2000, "one TPDO1 of each node per SYNC")
    check(s["steps"] == 2000 and s["sides"]["left"]["syncs"] == 2000, "one plant step per SYNC: %d" % s["steps"])
    v = sensor_values(rows)
    w = {k: sp for k, _, sp in v}
    tq = {k: t for k, t, _ in v}
    # Mean encoder speed over two 50-period windows 0.95 s apart (a single sample is
    # quantised to 0.096 rad/s; a window mean to 0.002 rad/s).
    w0 = sum(w[k] for k in range(1001, 1051)) / 50
    w1 = sum(w[k] for k in range(1951, 2001)) / 50
    alpha = (w1 - w0) / 0.95
    j_fw = 400 * 2.36 ** 2
    j_eq = 507 + j_fw
    # J alpha = T - (24 + 0.5) w - 20 (eq. 40 bench friction, flywheel bearing in flywheel.yaml)
    alpha_exp = (10000 - 24.5 * (w0 + w1) / 2 - 20) / j_eq
    check(abs(alpha - alpha_exp) < 0.005 * alpha_exp,
          "alpha %.4f rad/s^2 = (T - friction) / J_eq %.4f within 0.5 %% (window means, eq. 39 ringing)" % (alpha, alpha_exp))
    check(abs(alpha - 10000 / j_eq) < 0.03 * 10000 / j_eq, "alpha within 3 %% of T / J_eq = %.4f (friction)" % (10000 / j_eq))
    t_end = sum(tq[k] for k in range(1951, 2001)) / 50
    t_exp = -(j_fw * alpha_exp + 0.5 * w1 + 20)
    check(abs(t_end - t_exp) < 0.01 * abs(t_exp),
          "meter %.1f N*m = -(J_fw alpha + friction) %.1f within 1 %% (noise sd 5 N*m, LSB 0.5)" % (t_end, t_exp))


def two_sided_run(tag, seed):
    specs = {"left": bus(tag + "L"), "right": bus(tag + "R")}
    # Seeded noise on both meters, random frame drops on the left, a spike on the right. The
    # left master waits 20 ms for a lost TPDO; the right one, which loses none, 500 ms, so
    # that the left's waits never make the right one time out (lock-step pairs the SYNCs).
    faults = ("t=0.2:frame-drop:rate=0.2:dur=0.2:side=left;"
              "t=0.5:torque-spike:torque=3000:side=right:dur=0.02")
    sim = start_sim("vehicle.yaml", specs, "--seed", str(seed), "--faults", faults)
    logs = {side: os.path.join(TMP, "%s-%s.log" % (tag, side)) for side in specs}
    wait = {"left": "20", "right": "500"}
    ms = {side: master(specs[side], "--periods", "800", "--torque-nm", "1500", "--wait-ms", wait[side],
                       log=logs[side]) for side in specs}
    res = {side: master_result(p) for side, p in ms.items()}
    s = stop_sim(sim)
    return res, s, {side: open(logs[side], "rb").read() for side in specs}


def case_determinism():
    r1, s1, l1 = two_sided_run("d1", 11)
    r2, s2, l2 = two_sided_run("d2", 11)
    r3, s3, l3 = two_sided_run("d3", 12)
    for side in ("left", "right"):
        check(len(l1[side]) > 20000, "%s trace has data (%d bytes)" % (side, len(l1[side])))
        check(l1[side] == l2[side], "%s: same seed, identical TPDO trace byte for byte" % side)
        check(l1[side] != l3[side], "%s: another seed, another trace" % side)
    check(s1["steps"] == s2["steps"], "same number of steps")
    check(s1["sides"]["left"]["syncs"] == s1["sides"]["right"]["syncs"] == s1["steps"],
          "lock-step: one step per pair of SYNCs (%s)" % s1["steps"])
    check(s1["sides"]["left"]["dropped"] > 0, "the frame-drop fault dropped frames")


# The master waits 10 ms (wall time) for a TPDO that does not come. A frame that is only
# slow (the machine busy for more than that) is then counted missed as well, so the counts
# that must be zero may be up to SLACK.
FAULT_MASTER = ["--periods", "1000", "--torque-nm", "3000", "--wait-ms", "10"]
SLACK = 2


def case_silent_node():
    m, s, rows = run_one("flywheel.yaml", FAULT_MASTER, ["--faults", "t=0.4:silent-node:node=drive:dur=0.3"], tag="sn")
    check(m["drive_hb_lost"] and not m["sensor_hb_lost"], "drive heartbeat lost, sensor's not: faults %d" % m["faults"])
    check(m["drive_pdo_missed"] >= 250 and m["sensor_pdo_missed"] <= SLACK,
          "drive TPDOs missing for the 300 silent periods: %d" % m["drive_pdo_missed"])
    ks = [k for k, cob, _ in rows if cob == 0x185]
    gap = [k for k in range(ks[0], ks[-1]) if k not in set(ks)]
    check(280 <= len(gap) <= 310, "no drive TPDO in one gap of ~300 periods (%d)" % len(gap))


def case_frame_drop():
    m, s, _ = run_one("flywheel.yaml", ["--periods", "1500", "--torque-nm", "1000", "--wait-ms", "10"],
                      ["--faults", "t=0.1:frame-drop:rate=0.3:node=torque", "--seed", "3"], tag="fd")
    frac = m["sensor_pdo_missed"] / 1400.0
    # 30 % of ~1400 sensor frames: sd 1.2 %, so 5 sd
    check(abs(frac - 0.3) < 0.06, "sensor TPDOs missed %.3f of the periods, rate 0.3" % frac)
    check(m["drive_pdo_missed"] <= SLACK, "drive frames untouched (%d missed)" % m["drive_pdo_missed"])


def case_frame_delay():
    m, s, rows = run_one("flywheel.yaml", FAULT_MASTER + [], ["--faults", "t=0.3:frame-delay:delay=0.0025:node=drive:dur=0.2"], tag="fl")
    # In lock-step a delayed frame goes with the first step at or after its time: 3 periods.
    check(3 <= m["drive_pdo_missed"] <= 3 + SLACK, "3 periods without a drive TPDO when the delay starts: %d" % m["drive_pdo_missed"])
    check(m["drive_pdos"] == m["syncs"], "no drive TPDO lost (%d of %d)" % (m["drive_pdos"], m["syncs"]))
    check(not m["drive_hb_lost"], "heartbeat not lost")
    per_k = {}
    for k, cob, _ in rows:
        if cob == 0x185:
            per_k[k] = per_k.get(k, 0) + 1
    check(3 <= sum(1 for n in per_k.values() if n == 2) <= 3 + SLACK, "three periods with two drive TPDOs when it ends")
    check(s["sides"]["left"]["delayed"] >= 190, "~200 frames delayed (%d)" % s["sides"]["left"]["delayed"])


def case_stuck_sensor():
    m, s, rows = run_one("flywheel.yaml", FAULT_MASTER, ["--faults", "t=0.5:stuck-sensor:node=torque"], tag="ss")
    v = sensor_values(rows)
    before = [t for k, t, _ in v if 300 <= k < 500]
    after = [t for k, t, _ in v if k >= 510]
    check(len(set(before)) > 50, "live meter changes (noise sd 5 N*m): %d distinct values" % len(set(before)))
    check(len(set(after)) == 1, "stuck meter repeats one value: %d distinct" % len(set(after)))
    sp = [w for k, _, w in v if k >= 510]
    check(sp[-1] > sp[0] + 0.3, "the encoder still moves (%.3f -> %.3f rad/s)" % (sp[0], sp[-1]))


def case_torque_spike():
    m, s, rows = run_one("flywheel.yaml", ["--periods", "1200", "--torque-nm", "0", "--wait-ms", "10"],
                         ["--faults", "t=1:torque-spike:torque=20000:side=left:dur=0.05"], tag="ts")
    v = {k: t for k, t, _ in sensor_values(rows)}
    base = sum(v[k] for k in range(900, 1000)) / 100
    peak = max(abs(v[k] - base) for k in range(1000, 1060))
    share = 20000 * 507 / (507 + 400 * 2.36 ** 2)
    check(abs(peak - share) < 0.03 * share, "meter jumps by the bench's share J_b/J of the spike: %.0f vs %.0f N*m (3 %%)" % (peak, share))


def case_drive_fault():
    # From a faults file this time (--faults FILE), as tb_plant_faults_load reads it.
    ff = os.path.join(TMP, "faults.yaml")
    with open(ff, "w") as f:
        f.write("faults:\n  - t=0.3:drive-fault:code=0x2310:side=left\n")
    m, s, rows = run_one("flywheel.yaml", FAULT_MASTER, ["--faults", ff], tag="df")
    check(m["drive_emcy"] and m["drive_emcy_code"] == 0x2310, "EMCY 0x2310 seen: %s" % m["drive_emcy_code"])
    check(m["drive_fault_state"] and m["drive_state"] == "fault", "statusword says fault: %s" % m["drive_state"])
    emcy = [(k, d) for k, cob, d in rows if cob == 0x85]
    check(len(emcy) >= 1 and emcy[0][1][:2] == b"\x10\x23", "EMCY frame 0x85 with code 0x2310 in the trace")
    check(emcy and 295 <= emcy[0][0] <= 310, "EMCY at t = 0.3 s (period %s)" % (emcy[0][0] if emcy else None))
    check(s["sides"]["left"]["drive_faults"] == 1, "one drive fault raised")


def case_bus_off():
    m, s, rows = run_one("flywheel.yaml", FAULT_MASTER, ["--faults", "t=0.3:bus-off:dur=0.3"], tag="bo")
    check(m["drive_hb_lost"] and m["sensor_hb_lost"], "both heartbeats lost: faults %d" % m["faults"])
    check(m["drive_pdo_missed"] >= 250 and m["sensor_pdo_missed"] >= 250, "TPDOs missing while bus-off")
    check(s["sides"]["left"]["rx_bus_off"] > 0, "devices heard nothing while bus-off")
    # The drive lost the master's heartbeat and stopped by itself: the master never sees
    # operation enabled again without a new request (drive_dropouts), so it ends disabled.
    check(m["drive_state"] != "operation enabled", "drive not enabled after the bus came back: %s" % m["drive_state"])
    ks = [k for k, cob, _ in rows if cob == 0x185]
    check(ks and ks[-1] >= 900, "TPDOs again after the bus-off ended")


def case_realtime():
    # On the wall clock: the machine is qualified first (tests/lib/rtqual.py): a bare
    # clock_nanosleep loop alone, then beside the run; exit 77 (skip) with its figures where
    # it does not hold 1 kHz. Its priority is the master's (time-shared): tb-bsim-master's
    # SYNC clock is what the phase figures judge (tb-benchsim itself has SCHED_FIFO 40).
    rt = rtqual.Qualifier(os.path.join(TBIN, "rt_baseline"), "benchsim_realtime", 1000.0,
                          priority=0)
    rt.precheck()
    rt.start()
    try:
        s, m = realtime_run("rt")
    finally:
        own = "; ".join(FAILS) or "no check failed"
        rt.stop(own=own)
    L = s["sides"]["left"]
    # The simulator steps 250 us (0.25 period) after SYNC: a SYNC later than that makes a
    # step without SYNC and then an extra SYNC in the next step; either process's late
    # wake-up can do it, so each is allowed 2 x the bare loop's wake-ups later than 0.25
    # period (+ PLUS). A phase error above 100 us (0.1 period) is a wake-up later than 0.1
    # period of the master or the simulator. A drive TPDO the master misses is a step it
    # did not see in time: the same 0.25 period.
    check(*rt.within("steps without SYNC", L["steps_no_sync"], "late.0.25"))
    check(*rt.within("extra SYNCs", L["extra_syncs"], "late.0.25"))
    check(*rt.within("|phase error| above 100 us", s["phase_outliers"], "late.0.1"))
    check(*rt.within("drive TPDOs the master missed", m["drive_pdo_missed"], "late.0.25"))


def realtime_run(tag):
    spec = bus(tag)
    sim = start_sim("flywheel.yaml", {"left": spec}, "--clock", "realtime")
    m = master_result(master(spec, "--clock", "realtime", "--periods", "3000", "--torque-nm", "5000"))
    s = stop_sim(sim)
    L = s["sides"]["left"]
    syncs = L["syncs"]
    print("real time: %s" % json.dumps(s))
    print("master: %s" % json.dumps(m))
    check(syncs == 3000, "3000 SYNCs received")
    check(s["phase_syncs"] >= 0.9 * syncs, "locked within the first 10 %% of the run (%d SYNCs after)" % s["phase_syncs"])
    # The mean is over every SYNC, so that a few late wake-ups hardly move it: 5 % of the
    # period on a machine that holds the rate.
    check(s["mean_abs_phase_error_ns"] < 50000, "mean |phase error| %.1f us < 50 us (5 %% of the period), largest %.1f us" % (s["mean_abs_phase_error_ns"] / 1e3, s["max_phase_error_ns"] / 1e3))
    return s, m


def case_bad_input():
    def run(args):
        p = subprocess.run([SIM] + args, capture_output=True, text=True, timeout=20)
        return p.returncode, p.stderr
    bad = os.path.join(TMP, "bad.yaml")
    with open(bad, "w") as f:
        f.write("rig: flywheel\nstations:\n  left:\n    bench:\n      inertia_kgm2: -3\n")
    rc, err = run(["--bench", bad, "--bus", "left=udpbus:x", "--no-dds"])
    check(rc == 2 and "bad.yaml:5" in err and "inertia_kgm2" in err, "bench error names file:line: field (%d, %s)" % (rc, err.strip()))
    rc, err = run(["--bench", os.path.join(BENCHES, "flywheel.yaml"), "--bus", "right=udpbus:x", "--no-dds"])
    check(rc == 2 and "no right station" in err, "flywheel has no right side (%d, %s)" % (rc, err.strip()))
    rc, err = run(["--bench", os.path.join(BENCHES, "flywheel.yaml"), "--bus", "left=udpbus:x", "--faults", "t=1:frame-drop:rate=1.5"])
    check(rc == 2 and "rate" in err, "bad fault text (%d, %s)" % (rc, err.strip()))
    badf = os.path.join(TMP, "badfaults.yaml")
    with open(badf, "w") as f:
        f.write("faults:\n  - t=1:frame-drop:rate=0.1\n  - t=2:no-such-kind\n")
    rc, err = run(["--bench", os.path.join(BENCHES, "flywheel.yaml"), "--bus", "left=udpbus:x", "--faults", badf, "--no-dds"])
    check(rc == 2 and "badfaults.yaml:3" in err, "bad faults file names file:line (%d, %s)" % (rc, err.strip()))
    rc, err = run(["--bench", os.path.join(BENCHES, "flywheel.yaml"), "--bus", "left=bogus:x", "--no-dds"])
    check(rc == 2 and "bogus" in err, "bad bus spec (%d, %s)" % (rc, err.strip()))
    rc, err = run(["--bench", os.path.join(BENCHES, "vehicle.yaml"), "--bus", "left=udpbus:x", "--bus", "right=udpbus:x"])
    check(rc == 2 and "one bus per side" in err, "same bus for both sides (%d)" % rc)
    rc, err = run(["--bench", os.path.join(BENCHES, "flywheel.yaml")])
    check(rc == 2 and "--bus" in err, "no bus (%d)" % rc)
    rc, err = run(["--rate-hz", "0"])
    check(rc == 2 and "rate-hz" in err, "bad rate (%d)" % rc)
    p = subprocess.run([SIM, "--help"], capture_output=True, text=True)
    check(p.returncode == 0 and "--faults" in p.stdout and "lockstep" in p.stdout, "--help")
    # --duration-s ends a lock-step run after that much simulated time, exit 0
    spec = bus("du")
    sim = start_sim("flywheel.yaml", {"left": spec}, "--duration-s", "0.5")
    m = master(spec, "--periods", "2000", "--wait-ms", "20")
    out, err = sim.communicate(timeout=60)
    m.kill()
    m.wait()
    check(sim.returncode == 0, "exit 0 after --duration-s (%s)" % err.strip())
    j = json.loads(out)
    check(j["steps"] == 500 and j["stop"] == "duration", "stopped after 500 steps = 0.5 s simulated (%d)" % j["steps"])


def case_dds_truth():
    # The truth topic at 100 Hz of simulated time: 1 s of lock-step gives 100 samples.
    spec = bus("tr")
    args = [SIM, "--bench", os.path.join(BENCHES, "flywheel.yaml"), "--bus", "left=" + spec,
            "--json", "--quiet", "--duration-s", "1", "--domain", str(os.getpid() % 200 + 20),
            "--partition", "bsim-test-%d" % os.getpid()]
    sim = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(0.5)
    m = master(spec, "--periods", "3000", "--wait-ms", "20", "--torque-nm", "1000")
    out, err = sim.communicate(timeout=60)
    m.kill()
    m.wait()
    check(sim.returncode == 0, "exit 0 (%s)" % err.strip())
    j = json.loads(out)
    check(j["steps"] == 1000, "1000 steps")
    check(j["truth_written"] == 100 and j["truth_overflows"] == 0,
          "100 truth samples written, none lost (%d, %d)" % (j["truth_written"], j["truth_overflows"]))


def case_speed():
    # Benchmark (label bench): 60 s of the vehicle bench at 1 kHz in lock-step, both sides,
    # two test masters over the udpbus. A figure, not a pass/fail on speed.
    specs = {"left": bus("spL"), "right": bus("spR")}
    sim = start_sim("vehicle.yaml", specs)
    t0 = time.monotonic()
    ms = [master(specs[side], "--periods", "60000", "--torque-nm", "500") for side in specs]
    res = [master_result(p) for p in ms]
    wall = time.monotonic() - t0
    s = stop_sim(sim)
    check(s["steps"] == 60000, "60000 steps (%d)" % s["steps"])
    print("BENCH tb-benchsim lock-step, vehicle bench, 2 buses, 1 kHz: 60 s simulated in "
          "%.2f s wall (%.1fx real time, %.1f us per period incl. CAN round trips)"
          % (wall, 60.0 / wall, wall / 60000 * 1e6))


def case_station():
    # The contract end to end: two tb-station processes (the lead's) as the masters of both
    # buses, in lock-step, 2 s of station time. Without a run (no tb-master) the stations
    # boot and configure the devices and exchange SYNC and PDOs with the drives disabled.
    station = os.path.join(BIN, "tb-station")
    specs = {"left": bus("stL"), "right": bus("stR")}
    dom = str(os.getpid() % 200 + 20)
    part = "bsim-st-%d" % os.getpid()
    sim = start_sim("vehicle.yaml", specs)  # the stations use DDS; the bench needs none here
    st = [subprocess.Popen([station, "--side", side, "--can", specs[side], "--clock", "lockstep",
                            "--domain", dom, "--partition", part, "--duration-s", "2", "--no-rt",
                            "--lockstep-pace", "free", "--quiet"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
          for side in specs]
    for p in st:
        out, err = p.communicate(timeout=60)
        check(p.returncode == 0, "tb-station exits 0 (%s: %s)" % (p.returncode, err.strip()[-300:]))
    s = stop_sim(sim)
    L, R = s["sides"]["left"], s["sides"]["right"]
    print("bench: %s" % json.dumps(s))
    check(s["steps"] >= 1900, "about 2 s of lock-step periods (%d steps)" % s["steps"])
    check(abs(L["syncs"] - R["syncs"]) <= 1 and abs(L["syncs"] - s["steps"]) <= 1,
          "both buses' SYNCs paired (%d, %d, %d steps)" % (L["syncs"], R["syncs"], s["steps"]))
    check(L["syncs_ignored"] + R["syncs_ignored"] == 0, "stations in step (%d, %d ignored)"
          % (L["syncs_ignored"], R["syncs_ignored"]))
    check(L["tx_frames"] >= 2 * s["steps"] and R["tx_frames"] >= 2 * s["steps"],
          "two TPDOs per period and more went to each station")
    check(L["backlog_full"] == 0 and R["backlog_full"] == 0, "no frame lost in the backlog")


CASES = {
    "station": case_station,
    "speed": case_speed,
    "dds-truth": case_dds_truth,
    "startup": case_startup, "determinism": case_determinism, "silent-node": case_silent_node,
    "frame-drop": case_frame_drop, "frame-delay": case_frame_delay,
    "stuck-sensor": case_stuck_sensor, "torque-spike": case_torque_spike,
    "drive-fault": case_drive_fault, "bus-off": case_bus_off, "realtime": case_realtime,
    "bad-input": case_bad_input,
}

if __name__ == "__main__":
    if CASE not in CASES:
        print(__doc__)
        sys.exit(2)
    try:
        CASES[CASE]()
    except Exception as e:  # a crash is a failure too, with its reason
        FAILS.append("exception: %r" % e)
        print("FAIL exception: %r" % e)
    sys.exit(1 if FAILS else 0)
