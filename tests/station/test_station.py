#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# tb-station as a process against tb-benchsim in lock-step on the udpbus: each mode, each
# fault, rejected parameters, late start, restart while idle, refused configurations; and on
# the wall clock: repeated cycle overruns and a sample ring overflow.
"""Usage: test_station.py BIN_DIR SOURCE_DIR CASE  (docs/station.md, Tests)"""
import os
import re
import signal
import subprocess
import sys
import time

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
from stationtest import SIDES, alarm, linear_fit, main
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "lib"))
import rtqual  # noqa: E402  (tests/lib: real-time qualification of the wall-clock cases)

RATE = 1000.0
J_FLYWHEEL_EQ = 507 + 400 * 2.36 ** 2  # flywheel.yaml: bench + plates through 1:2.36 = 2734.84


def samples(b, side, run_id, lo=0, hi=10 ** 9, cols="seq, speed_meas_rad_s, torque_meas_nm"):
    return b.query("SELECT %s FROM samples WHERE side = ? AND run_id = ? AND seq BETWEEN ? AND ? "
                   "ORDER BY seq" % cols, (side, run_id, lo, hi))


def run_scenario(b, scenario, run_id, stations, timeout=90):
    """stations: [(side, bus, extra args)]; starts them and the recorder, runs tb-master."""
    b.recorder()
    for side, bus, extra in stations:
        b.station(side, bus, *extra)
    rc, v = b.verdict(b.master(scenario, run_id), timeout)
    return rc, v


def case_torque(b):
    # Each station on a flywheel rig of its own (the flywheel rig has one side).
    b.benchsim("deploy/benches/flywheel.yaml", {"left": "L"}, name="sim-left")
    b.benchsim("deploy/benches/flywheel.yaml", {"left": "R"}, name="sim-right", dds=False)
    rc, v = run_scenario(b, "tests/station/torque.yaml", "tq", [("left", "L", ()), ("right", "R", ())])
    b.check(rc == 0 and v.get("verdict") == "pass", "tb-master passes the torque run (exit %d)" % rc)
    b.check(b.wait_rows("SELECT count(*) FROM samples WHERE run_id = 'tq-r1' AND seq = 2000", n=2),
            "both sides recorded through 2 s")
    for k, side in enumerate(("left", "right")):
        rows = samples(b, k, "tq-r1", 500, 2000)
        t = [r[0] / RATE for r in rows]
        alpha, w_mean = linear_fit(t, [r[1] for r in rows])
        # J_eq α = T − 24.5 ω − 20 (eq. 40 bench friction + the flywheel bearing, as the
        # plant models them referred to the shaft: docs/benchsim.md). Least-squares slope of
        # the encoder speed over 0.5..2 s: the 0.096 rad/s quantisation averages to ~1e-4;
        # 0.5 % leaves room for the eq. 39 motor ringing after the start.
        expect = (10000 - 24.5 * w_mean - 20) / J_FLYWHEEL_EQ
        b.check(len(rows) == 1501 and abs(alpha / expect - 1) < 0.005,
                "%s: α %.4f rad/s² = (T − friction) / J_eq %.4f within 0.5 %% (%d samples)"
                % (side, alpha, expect, len(rows)))
        # The meter between bench and flywheel carries the flywheel's share: −(J_fw α + 0.5 ω + 20).
        t_mean = sum(r[2] for r in rows) / len(rows)
        t_exp = -(400 * 2.36 ** 2 * alpha + 0.5 * w_mean + 20)
        b.check(abs(t_mean / t_exp - 1) < 0.01,
                "%s: meter %.1f N·m = −(J_fw α + friction) %.1f within 1 %% (noise sd 5 N·m)"
                % (side, t_mean, t_exp))
    for name in ("sim-left", "sim-right"):
        s = b.benchsim_summary(name)
        b.check(s.get("sides", {}).get("left", {}).get("drive_state") != "operation enabled",
                "%s: drive not enabled after the stop (%s)" % (name, s.get("sides", {}).get("left", {}).get("drive_state")))


def case_inertia(b):
    b.benchsim("deploy/benches/calib-back-to-back.yaml", {"left": "L", "right": "R"})
    rc, v = run_scenario(b, "tests/station/inertia.yaml", "in", [("left", "L", ()), ("right", "R", ())])
    b.check(rc == 0 and v.get("verdict") == "pass", "tb-master passes the inertia run (exit %d)" % rc)
    b.check(b.wait_rows("SELECT count(*) FROM samples WHERE run_id = 'in-r1' AND seq = 3000", n=2),
            "both sides recorded through 3 s")
    rows = samples(b, 1, "in-r1", 500, 3000)
    alpha, w_mean = linear_fit([r[0] / RATE for r in rows], [r[1] for r in rows])
    t_mean = sum(r[2] for r in rows) / len(rows)
    b.check(alpha > 1.0, "right: the shaft accelerates (α %.4f rad/s²)" % alpha)
    # The right station makes its end behave as J_sim: J_sim α = T_meas (the meter between the
    # two ends). Least-squares α over 0.5..3 s against the window's mean torque; 0.5 %: the
    # meter's noise (5 N·m) and the thermal drift of the rig (tb-calib's sweep: 0.01 %).
    expect = abs(t_mean) / 2000.0
    b.check(abs(alpha / expect - 1) < 0.005,
            "right: α %.4f = |T_meas| / J_sim %.4f within 0.5 %%" % (alpha, expect))
    # The whole shaft: (J_left + J_sim) α = T_left − 24 ω (left bench, eq. 40), 1 %: the
    # left end's thermal drift of friction and motor gain is not in this formula.
    whole = (10000 - 24 * w_mean) / (507 + 2000)
    b.check(abs(alpha / whole - 1) < 0.01,
            "shaft: α %.4f = (T − 24 ω) / (507 + J_sim) %.4f within 1 %%" % (alpha, whole))
    s = b.benchsim_summary()
    b.check(all(x.get("drive_state") != "operation enabled" for x in s.get("sides", {}).values()),
            "drives not enabled after the stop")


def case_road_load(b):
    b.benchsim("deploy/benches/vehicle-random-torque.yaml", {"left": "L", "right": "R"})
    rc, v = run_scenario(b, "tests/station/road.yaml", "rl", [("left", "L", ()), ("right", "R", ())])
    b.check(rc == 0 and v.get("verdict") == "pass",
            "tb-master passes the road-load run, speed error within 2 km/h (exit %d)" % rc)
    b.check(b.wait_rows("SELECT count(*) FROM samples WHERE run_id = 'rl-r1' AND seq = 4000", n=2),
            "both sides recorded through 4 s")
    # tracked-30t.yaml: m = 30 t, f = 0.05, R = 0.2857 m, rho C_D A = 1.2258 * 1.0 * 6.5, half each
    m, g, f, r_m, rho_cda = 30000.0, 9.81, 0.05, 0.2857, 1.2258 * 1.0 * 6.5
    # J_e (eq. 34) split by left_share 0.5, less the vehicle's own inertia physically on the
    # shaft (its sprocket: physical_inertia_kgm2 of the station file, docs/plant.md)
    with open(b.path("deploy/stations/station.yaml")) as fh:
        phys = float(re.search(r"^physical_inertia_kgm2:\s*([0-9.eE+-]+)", fh.read(), re.M).group(1))
    j_share = 2723.6 / 2 - phys
    for k, side in enumerate(("left", "right")):
        rows = samples(b, k, "rl-r1", 0, 4000, cols="seq, speed_meas_rad_s, target_speed_rad_s, "
                       "target_accel_rad_s2, torque_meas_nm, road_torque_nm, distance_m")
        if not b.check(len(rows) == 4001, "%s: 4001 samples, no gap (%d)" % (side, len(rows))):
            continue
        # Speed tracking: the paper's 2 km/h (1.944 rad/s, §5.2) after the first 0.5 s.
        err = max(abs(r[2] - r[1]) for r in rows if r[0] >= 500)
        b.check(err < 1.944, "%s: max |ω_em − ω| %.3f rad/s below 1.944 (2 km/h)" % (side, err))
        # Road load, eq. 1-4 on the flat: T = R/2 (m g f + ½ ρ C_D A (ω R)²) at the model speed.
        worst = max(abs(r[5] / (0.5 * r_m * (m * g * f + 0.5 * rho_cda * (r[2] * r_m) ** 2)) - 1)
                    for r in rows[1:])
        b.check(worst < 1e-6, "%s: road torque = R/2 (m g f + ½ρC_DA v²) within 1e-6 (%.1g; "
                "both in double precision)" % (side, worst))
        # Eq. 6 on this side: J_e/2 · dω_em/dt = T_meas − T_road, the acceleration of sample k
        # from the torques of cycle k−1 (the model steps after the sample's values are taken).
        # 0.1 N·m: the CVODE step's tolerance, against torques of thousands of N·m.
        res = max(abs(rows[i][3] * j_share - (rows[i - 1][4] - rows[i - 1][5]))
                  for i in range(2, len(rows)))
        b.check(res < 0.1, "%s: J_e/2 · α_em = T_meas − T_road within 0.1 N·m (%.4f)" % (side, res))
        b.check(rows[-1][6] > 1.0 and rows[-1][2] > 1.0,
                "%s: the vehicle moves (%.2f m, %.2f rad/s)" % (side, rows[-1][6], rows[-1][2]))
    s = b.benchsim_summary()
    b.check(all(x.get("drive_state") != "operation enabled" for x in s.get("sides", {}).values()),
            "drives not enabled after the stop")


# ---- faults -------------------------------------------------------------------------------

# Faults are scheduled in the simulator's time, which starts with the first SYNC. In
# lock-step the stations run idle cycles as fast as the simulator answers while the master
# discovers and configures them (about 1 s of simulated time on the vehicle bench, where the
# two stations pace each other), so a fault at 4 s lands in the 30 s run of fault-run.yaml;
# the check that configure and wait_ready passed tells when it did not.
FAULT_T = 4


def fault_case(b, code, severities, states, faults=None, side="left", config=None,
               bench="deploy/benches/vehicle.yaml",
               scenario="tests/station/fault-run.yaml", action=None):
    """Run until a fault; check the alarm, the station's end state and the drive's truth."""
    buses = {"left": "L", "right": "R"}
    sim_args = ["--faults", faults] if faults else []
    if "flywheel" in bench:  # one side per flywheel rig, as in case_torque
        b.benchsim(bench, {"left": "L"}, *sim_args, name="sim-left")
        b.benchsim(bench, {"left": "R"}, name="sim-right", dds=False)
    else:
        b.benchsim(bench, buses, *sim_args, name="sim-both")
    b.recorder()
    for s in ("left", "right"):
        extra = ("--config", b.write("station-%s.yaml" % s, config)) if config and s == side else ()
        b.station(s, buses[s], *extra, config=None if extra else "deploy/stations/station.yaml")
    m = b.master(scenario, "f" + b.case[:8])
    if action:
        action(b, m)
    rc, v = b.verdict(m, 150)
    steps = v.get("steps", [])
    run = steps[2] if len(steps) > 2 else {}
    if not action:  # (a killed master gives no verdict)
        b.check(rc == 1 and v.get("verdict") == "fail" and run.get("result") == "fail",
                "tb-master fails the run step (exit %d, run: %s)" % (rc, run.get("reason")))
        b.check(all(x.get("result") == "pass" for x in steps[:2]), "configure and wait_ready passed "
                "before the fault: %s" % [(x.get("name"), x.get("result")) for x in steps[:2]])
    st = b.wait_state([side], states, 20)
    me = b.side_status(side, st or b.status())
    a = alarm(me, code)
    b.check(a is not None and a["severity"] in severities,
            "%s: %s with severity %s (alarms %s)" % (side, code, "/".join(severities),
                                                   [(x["code"], x["severity"]) for x in (me or {}).get("alarms", [])]))
    b.check(st is not None, "%s: ends in %s (%s)" % (side, "/".join(states), (me or {}).get("state")))
    b.check(b.wait_rows("SELECT count(*) FROM alarms WHERE side = ? AND code = ?",
                        (0 if side == "left" else 1, ALARM_CODES[code]), 1),
            "%s: the recorder stored the %s alarm" % (side, code))
    other = "right" if side == "left" else "left"
    b.check(b.wait_state([other], ["configured", "fault", "estop", "idle"], 60) is not None,
            "%s: stopped too (the master's stop, or by itself)" % other)
    settle(b)
    sims = [n for n in ("sim-both", "sim-left", "sim-right") if n in b.procs]
    for n in sims:
        sm = b.benchsim_summary(n)
        for sname, x in sm.get("sides", {}).items():
            b.check(x.get("drive_state") != "operation enabled",
                    "%s %s: drive not enabled at the end (%s)" % (n, sname, x.get("drive_state")))
    return me


def settle(b, cycles=200):
    """Let both stations run this many more cycles (station time, not a sleep) before the
    simulator's final drive state is read: a disable sent in the last cycle reaches the drive
    with the next SYNCs."""
    st = b.status()
    c0 = {x["side"]: x["loop"]["cycles"] for x in st.get("stations", []) if x.get("alive")}
    ok = b.wait_for("%d more cycles" % cycles, lambda s: all(
        x["loop"]["cycles"] >= c0.get(x["side"], 0) + cycles for x in s.get("stations", [])
        if x.get("alive")), 30)
    b.check(ok is not None, "both stations ran %d more cycles after the fault" % cycles)


ALARM_CODES = {"ALARM_PARAM_REJECTED": 1, "ALARM_OVERSPEED": 2, "ALARM_OVERTORQUE": 3,
               "ALARM_TRACKING_ERROR": 4, "ALARM_SENSOR_IMPLAUSIBLE": 5, "ALARM_DRIVE_FAULT": 6,
               "ALARM_HEARTBEAT_LOST": 7, "ALARM_BUS_OFF": 8, "ALARM_CYCLE_OVERRUN": 9,
               "ALARM_MASTER_LOST": 10, "ALARM_RING_OVERFLOW": 11, "ALARM_STOP_TIMEOUT": 12}
STOPPED = ("fault", "estop")


# The silent node and bus-off last 0.4 s: past the 200 ms heartbeat timeout, and short, as
# the station waits 10 ms of wall time a cycle for the TPDOs that do not come (lock-step).
def case_silent_node(b):
    fault_case(b, "ALARM_HEARTBEAT_LOST", ["estop"], ["estop"],
               "t=%d:silent-node:node=drive:side=left:dur=0.4" % FAULT_T)


def case_bus_off(b):
    fault_case(b, "ALARM_HEARTBEAT_LOST", ["estop"], ["estop"],
               "t=%d:bus-off:side=left:dur=0.4" % FAULT_T)


def case_drive_fault(b):
    fault_case(b, "ALARM_DRIVE_FAULT", ["estop"], ["estop"],
               "t=%d:drive-fault:code=0x2310:side=left:dur=0.5" % FAULT_T)


def case_stuck_sensor(b):
    # The torque meter repeats one value bit for bit: 0.2 s while running is a stuck sensor.
    fault_case(b, "ALARM_SENSOR_IMPLAUSIBLE", ["controlled_stop"], ["fault"],
               "t=%d:stuck-sensor:node=torque:side=left:dur=5" % FAULT_T)


def case_torque_spike(b):
    # 45 kN·m on the sprocket for 50 ms: the meter jumps by about 64 % of it in one period
    # (20 kN·m gave 12.8 kN·m), beyond half the station's torque limit per ms (20 kN·m;
    # tb_stc_cfg_default takes half of limits.command_torque_nm), and stays below 45 kN·m.
    fault_case(b, "ALARM_SENSOR_IMPLAUSIBLE", ["controlled_stop"], ["fault"],
               "t=%d:torque-spike:torque=45000:side=left:dur=0.05" % FAULT_T)


def case_overspeed(b):
    # rated 5 rad/s: 10 kN·m on the flywheel (3.6 rad/s²) passes 1.1 x 5 after 1.5 s.
    fault_case(b, "ALARM_OVERSPEED", ["controlled_stop", "estop"], STOPPED,
               config="rated_speed_rad_s: 5\n", bench="deploy/benches/flywheel.yaml",
               scenario="tests/station/fault-torque.yaml")


def case_overtorque(b):
    # 10 kN·m on the flywheel: the meter carries the flywheel's share, about 8.05 kN·m, above
    # 7.5 kN·m (controlled stop) and below 1.25 x 7.5 (e-stop). With the drive-lag
    # compensation the meter does not overshoot, so this is a controlled stop: the torque
    # command ramps out at the stop rate (2 x 40 kN·m/s: 10 kN·m in 125 cycles), then the
    # drive is disabled. Without the compensation (eq. 39 rings) the meter overshoots past
    # 1.25 x 7.5 kN·m a few cycles later and the alarm is an e-stop: both are accepted.
    fault_case(b, "ALARM_OVERTORQUE", ["controlled_stop", "estop"], STOPPED,
               config="limits: {torque_nm: 7500}\n", bench="deploy/benches/flywheel.yaml",
               scenario="tests/station/fault-torque.yaml")
    rows = samples(b, 0, "f" + b.case[:8] + "-r1", cols="seq, torque_meas_nm, torque_cmd_nm")
    over = [r[0] for r in rows if abs(r[1]) > 7500]
    b.check(bool(over) and rows[-1][0] - over[0] <= 10000 / 80000 * RATE + 20,
            "left: the run ended within the 125-cycle torque ramp (+20) of the first reading above "
            "7.5 kN·m (%s, last %s)" % (over[:1], rows[-1][0] if rows else None))
    after = [abs(r[2]) for r in rows if over and r[0] > over[0]]
    b.check(bool(after) and max(after) < 12000 and after[-1] < 500,
            "left: after the alarm the command stays below 12 kN·m and ends near zero (max %.0f, "
            "last %.0f N·m)" % (max(after) if after else float("nan"), after[-1] if after else float("nan")))


def case_tracking_error(b):
    # The left motor is derated to 1 kN·m in the bench file (the plant's torque_max_nm; the
    # station still commands up to its 40 kN·m) and 3 kN·m push on the left sprocket for
    # 2 s from t = 4 s: the model (J_e/2 = 1362 kg·m², the road load) says 0.6 rad/s², the
    # bench (522 kg·m² against at most 1 kN·m) goes at about 3.7 rad/s², so the error passes
    # limits.tracking_rad_s (3 rad/s) and stays above it. The push ends before the
    # controlled stop has to bring the bench to rest (the motor can brake it at ~2 rad/s²).
    me = fault_case(b, "ALARM_TRACKING_ERROR", ["controlled_stop"], ["fault"],
                    "t=%d:torque-spike:torque=3000:side=left:dur=2" % FAULT_T,
                    bench="tests/station/derated.yaml")
    others = [(x["code"], x["severity"]) for x in (me or {}).get("alarms", [])
              if x["code"] != "ALARM_TRACKING_ERROR" and x["severity"] != "warn"]
    b.check(me is not None and not others, "left: no other alarm than a warning: the stop was the "
            "tracking error's (%s)" % others)
    rows = samples(b, 0, "f" + b.case[:8] + "-r1", cols="seq, speed_meas_rad_s, "
                   "target_speed_rad_s, target_accel_rad_s2, torque_cmd_nm")
    # The controlled stop starts where the target ramps down at stop_decel_rad_s2 (2 rad/s²;
    # while running the model accelerates): the first such sample follows the cycle that
    # raised the stop.
    stop = next((k for k, r in enumerate(rows) if r[3] < -1.5), None)
    if not b.check(stop is not None and rows[stop][0] == stop, "left: the target ramps down "
                   "(controlled stop) at seq %s, no gap before" % stop):
        return
    run = 0
    while run < stop and abs(rows[stop - 1 - run][2] - rows[stop - 1 - run][1]) > 3.0:
        run += 1
    # Above 3 rad/s for more than the 0.5 s hold: 500 or 501 cycles of 1 ms, as the float
    # sum of the periods falls (exact in lock-step, simulated time).
    b.check(500 <= run <= 501, "left: |ω_em − ω| above 3 rad/s for the %d cycles before the stop "
            "(0.5 s hold: 500..501)" % run)
    ramp = int(rows[stop - 1][2] / 2.0 * RATE) + 2  # cycles to ramp the target to 0, +2
    b.check(all(r[2] == 0.0 for r in rows[stop + ramp:]), "left: the target ramped from %.3f "
            "rad/s to 0 at 2 rad/s² (%d cycles) and stayed there" % (rows[stop - 1][2], ramp))
    b.check(rows[-1][4] == 0.0 and abs(rows[-1][1]) < 1.0,
            "left: the last sample (seq %d) has torque command 0 (%g N·m) near rest (%.3f rad/s "
            "below 1: the ramp-out from the saturated command lets the derated motor reverse "
            "the shaft a little)" % (rows[-1][0], rows[-1][4], rows[-1][1]))
    b.check(b.wait_rows("SELECT count(*) FROM status WHERE side = 0 AND state = 5"),
            "left: the recorder stored a FAULT status")


# ---- real time --------------------------------------------------------------------------
# Overruns and ring overflows do not exist in lock-step (no deadline; the cycle waits for the
# writer), so these cases run tb-benchsim and the left station on the wall clock: the flywheel
# rig, torque mode at 500 N·m for 8 s (realtime.yaml), the right side a stand-in station.
# The station asks for SCHED_FIFO and locked memory (a warning where not permitted), as
# run-scenario does. The machine is qualified first (tests/lib/rtqual.py): the bare
# clock_nanosleep loop at the station's priority, alone for 3 s and then beside the case;
# where it does not hold 1 kHz the case exits 77 (skipped) with the loop's figures, and the
# station's own overruns are judged against the loop's.


def realtime_qualifier(b):
    """The bare loop (SCHED_FIFO 80, as the station) checked alone, then started beside."""
    exe = os.path.join(os.path.dirname(b.bin), "tests", "rt_baseline")
    rt = rtqual.Qualifier(exe, "station_" + b.case, RATE, priority=80)
    rt.precheck()
    rt.start()
    return rt


def realtime_baseline(b, rt, figure):
    """The loop's figures beside the case; exit 77 after stopping the bench where the
    machine did not hold the rate, printing the case's own figure and failed checks."""
    own = "%s; %s" % (figure, "; ".join(b.fails) or "no check failed")
    return rt.stop(cleanup=b.cleanup, own=own)


def realtime_run(b, *extra, config=None, judge_record=True):
    """Start the real-time bench; returns tb-master's process once the left station runs."""
    b.benchsim("deploy/benches/flywheel.yaml", {"left": "L"}, clock="realtime", dds=False,
               name="sim-left")
    b.recorder()
    time.sleep(0.3)  # the simulator's bus is open before the station resets the nodes
    cfg = ("--config", b.write("station-left.yaml", config)) if config else ()
    b.station("left", "L", *(cfg + extra), config=None if config else "deploy/stations/station.yaml",
              clock="realtime", rt=True)
    b.standin("right")
    m = b.master("tests/station/realtime.yaml", "rt", judge_record=judge_record)
    b.check(b.wait_state(["left"], ["running"], 40) is not None, "left: running in real time")
    return m


def realtime_drive_check(b):
    """The drive's state once the station had 0.5 s to disable it. Stops the simulator, so
    it comes after every check of the station's state (without its nodes the station soon
    e-stops with a lost heartbeat)."""
    time.sleep(0.5)
    sm = b.benchsim_summary("sim-left")
    drive = sm.get("sides", {}).get("left", {}).get("drive_state")
    b.check(drive not in (None, "operation enabled"), "left: drive not enabled at the end (%s)"
            % drive)


def case_overruns(b):
    # SIGSTOP / SIGCONT of the whole station for 300 ms: the control thread wakes 300
    # periods late, and tb_periodic counts each missed period start as an overrun (at
    # least 299: a sleep is never shorter than asked). Ten within 1 s are a controlled
    # stop, so one stall stops the run; up to four more are tried while it still runs.
    # heartbeat_ms.timeout 2 s (the station's consumer and the drive's master timeout):
    # the 300 ms silence must not also be a lost heartbeat (e-stop).
    rt = realtime_qualifier(b)
    m = realtime_run(b, config="heartbeat_ms: {timeout: 2000}\n")
    left = b.side_status("left") or {}
    over0 = left.get("loop", {}).get("overruns", 0)
    p = b.procs["station-left"]
    stalls = 0
    while stalls < 5:
        time.sleep(1.0)
        p.send_signal(signal.SIGSTOP)
        time.sleep(0.3)
        p.send_signal(signal.SIGCONT)
        stalls += 1
        if b.wait_state(["left"], ["stopping", "fault", "estop"], 2) is not None:
            break
    st = b.wait_state(["left"], ["fault"], 20)
    me = b.side_status("left", st or b.status()) or {}
    b.check(st is not None and stalls == 1, "left: FAULT after %d stall(s) of 300 ms (state %s)"
            % (stalls, me.get("state")))
    a = alarm(me, "ALARM_CYCLE_OVERRUN")
    b.check(a is not None and a["severity"] == "controlled_stop",
            "left: ALARM_CYCLE_OVERRUN, controlled stop (alarms %s)"
            % [(x["code"], x["severity"]) for x in me.get("alarms", [])])
    b.check(all(x["severity"] in ("info", "warn") for x in me.get("alarms", []) if x is not a),
            "left: no other alarm above a warning (no lost heartbeat)")
    over = me.get("loop", {}).get("overruns", 0) - over0
    b.check(over >= 250 * stalls, "left: status counts %d overruns over the stall(s), at least "
            "250 a stall (before: %d)" % (over, over0))
    b.check(b.wait_rows("SELECT count(*) FROM status WHERE side = 0 AND overruns >= ?",
                        (over0 + 250,)), "left: the recorder stored the overruns in the status")
    b.check(b.wait_rows("SELECT count(*) FROM alarms WHERE side = 0 AND code = ? AND severity = 2",
                        (ALARM_CODES["ALARM_CYCLE_OVERRUN"],)),
            "left: the recorder stored the controlled-stop alarm")
    rc, v = b.verdict(m, 60)
    b.check(rc == 1 and v.get("verdict") == "fail", "tb-master fails the run (exit %d: %s)"
            % (rc, [(x["name"], x["result"], x.get("reason")) for x in v.get("steps", [])]))
    realtime_drive_check(b)
    rows = samples(b, 0, "rt-r1", cols="seq, wakeup_latency_ns, torque_cmd_nm")
    b.check(rows and len(rows) == rows[-1][0] + 1, "left: every sample recorded, no gap (%d, "
            "last seq %s): the stall is shorter than the ring's 2 s" % (len(rows), rows[-1][0] if rows else None))
    late = max((r[1] for r in rows), default=0)
    b.check(late >= 250e6, "left: the samples show the late wake-up (%.1f ms, at least 250)"
            % (late / 1e6))
    b.check(rows and rows[-1][2] == 0.0, "left: the last sample's torque command is 0 (%s)"
            % (rows[-1][2] if rows else None))
    # Before the first stall the station ran as the machine let it: its overruns then (from
    # its start) against the loop's over the whole case, which began before the station.
    realtime_baseline(b, rt, "left: %d overruns before the first stall" % over0)
    b.check(*rt.within("left: overruns before the first stall", over0))


def case_ring_overflow(b):
    # The writer thread sleeps 3 s at the first sample of the run (a test-only option): the
    # 2048-record ring (2 s at 1 kHz) holds seq 1..2048, and the next ~950 pushes are refused.
    # The safety table makes an overflow a warning: the run goes on and passes, and the
    # master's normal stop ends it. The cycle numbers every sample whether or not its push
    # succeeded, so what is lost shows as one gap in seq, exactly as long as the count.
    rt = realtime_qualifier(b)
    # (tb-master leaves the record unjudged: the gap is the station's, on purpose; with the
    # record judged the run fails on it, as issue 15 asks: tests/recorder.)
    m = realtime_run(b, "--test-stall-writer-ms", "3000", "--allow-test-faults",
                     judge_record=False)
    rc, v = b.verdict(m, 60)
    b.check(rc == 0 and v.get("verdict") == "pass", "tb-master passes the run: a warning and "
            "missing samples allowed (exit %d: %s)"
            % (rc, [(x["name"], x["result"], x.get("reason")) for x in v.get("steps", [])]))
    st = b.wait_state(["left"], ["configured"], 20)
    me = b.side_status("left", st or b.status()) or {}
    b.check(st is not None, "left: CONFIGURED after the master's stop (%s)" % me.get("state"))
    realtime_drive_check(b)
    a = alarm(me, "ALARM_RING_OVERFLOW")
    b.check(a is not None and a["severity"] == "warn", "left: ALARM_RING_OVERFLOW, warning "
            "(alarms %s)" % [(x["code"], x["severity"]) for x in me.get("alarms", [])])
    ovf = me.get("loop", {}).get("ring_overflows", 0)
    over = me.get("loop", {}).get("overruns", 0)
    # 3 s of stall against 2.048 s of ring: 952 pushes refused at 1 kHz. A period the cycle
    # missed (an overrun) pushes nothing: fewer, by at most the station's overruns (and 10
    # for where the stall falls between cycles). The writer (time-shared) wakes and drains
    # 2048 records into DDS before the ring takes pushes again: more, by up to 1 s of them.
    lo = 952 - over - 10
    b.check(lo <= ovf <= 2000, "left: status counts %d ring overflows (952 - %d overruns - 10 = "
            "%d .. 2000)" % (ovf, over, lo))
    b.check(b.wait_rows("SELECT count(*) FROM status WHERE side = 0 AND ring_overflows = ?", (ovf,)),
            "left: the recorder stored the overflow count in the status")
    b.check(b.wait_rows("SELECT count(*) FROM alarms WHERE side = 0 AND code = ? AND severity = 1",
                        (ALARM_CODES["ALARM_RING_OVERFLOW"],)), "left: the recorder stored the alarm")
    b.check(b.wait_rows("SELECT count(*) FROM samples WHERE side = 0 AND run_id = 'rt-r1' AND "
                        "seq >= 7000", n=100), "left: samples recorded to the end of the run")
    rows = samples(b, 0, "rt-r1", cols="seq, torque_cmd_nm")
    seqs = [r[0] for r in rows]
    gaps = [(x, y) for x, y in zip(seqs, seqs[1:]) if y != x + 1]
    b.check(len(gaps) == 1 and seqs[0] == 0, "left: one gap in the recorded samples, from seq 0 "
            "on (%s)" % gaps[:5])
    if gaps:
        lost = sum(y - x - 1 for x, y in gaps)
        b.check(gaps[0][0] >= 2048, "left: continuous from 0 to the overflow: seq 0..%d (the "
                "ring's 2048 after seq 0)" % gaps[0][0])
        b.check(lost == ovf, "left: the samples missing (%d) are exactly the overflows counted (%d)"
                % (lost, ovf))
        g = b.query("SELECT from_seq, to_seq FROM gaps WHERE side = 0 AND run_id = 'rt-r1'")
        b.check(len(g) >= 1, "left: the recorder noted the gap (%s)" % g)
    b.check(rows and rows[-1][1] == 0.0, "left: the last sample's torque command is 0 (%s)"
            % (rows[-1][1] if rows else None))
    b.check("TEST FAULT" in b.log("station-left"), "left: the log says a test fault was armed")
    realtime_baseline(b, rt, "left: %d overruns over the run" % over)
    b.check(*rt.within("left: overruns over the run", over))


def kill_master(b, m):
    if b.wait_state(["left", "right"], ["running"], 40):
        m.kill()  # SIGKILL: no stop command; the stations see the run control's liveliness go


def case_master_lost(b):
    me = fault_case(b, "ALARM_MASTER_LOST", ["controlled_stop"], ["fault"], action=kill_master)
    other = b.side_status("right")
    b.check(other is not None and other["state"] == "fault" and alarm(other, "ALARM_MASTER_LOST"),
            "right: also stopped by itself (%s)" % (other or {}).get("state"))


# ---- run protocol ---------------------------------------------------------------------------


def estop_race(b, mode, seq):
    exe = os.path.join(os.path.dirname(b.bin), "tests", "estop_race")
    r = subprocess.run([exe, str(b.domain), b.partition, mode, str(seq)], capture_output=True,
                       text=True, env=b.env, timeout=60)
    b.check(r.returncode == 0, "estop_race %s %d sent (%s)" % (mode, seq, r.stderr.strip()))


def case_estop_race(b):
    """Issue 15: an e-stop is never dropped. (1) A CMD_ESTOP numbered like the START the
    stations already took (a tbctl racing the master) stops both running stations. (2) After
    a reset and a new configure, a tb_estop and a CMD_START published in the same instant
    leave both stations in ESTOP, not RUNNING."""
    two_flywheels(b)
    b.station("left", "L")
    b.station("right", "R")
    m = b.master("tests/station/estop.yaml", "es")
    st = b.wait_state(["left", "right"], ["running"], 60)
    b.check(st is not None, "both stations running the long torque run")
    seq = (b.side_status("left", st) or {}).get("command_seq", 0)
    estop_race(b, "collide", seq)
    st = b.wait_state(["left", "right"], ["estop"], 10)
    b.check(st is not None, "collide: both stations in estop after a CMD_ESTOP numbered %d, "
            "the START's own number" % seq)
    b.verdict(m)
    subprocess.run([os.path.join(b.bin, "tbctl")] + b.dds() + ["reset"], capture_output=True,
                   env=b.env, timeout=60)
    m = b.master("tests/station/late.yaml", "es2")
    # (the short run may already be over: configured again after its stop)
    st = b.wait_state(["left", "right"], ["ready", "running", "configured"], 60)
    b.check(st is not None, "reset and configured again")
    seq = max((b.side_status(k, st) or {}).get("command_seq", 0) for k in SIDES) + 10
    m.kill()
    estop_race(b, "together", seq)
    st = b.wait_state(["left", "right"], ["estop"], 10)
    b.check(st is not None, "together: a tb_estop and a CMD_START in the same instant leave both "
            "in estop (%s)" % [(b.side_status(k, b.status()) or {}).get("state") for k in SIDES])


def two_flywheels(b):
    """One flywheel rig per station: each station's lock-step clock runs on its own, so one
    station can be missing without holding the other's simulated time."""
    b.benchsim("deploy/benches/flywheel.yaml", {"left": "L"}, name="sim-left")
    b.benchsim("deploy/benches/flywheel.yaml", {"left": "R"}, name="sim-right", dds=False)


def case_rejected(b):
    # 1. A vehicle file with an out-of-range value: tb-master refuses it (exit 2, file:line:
    #    field) and publishes nothing, so the stations stay idle.
    vehicle = open(b.path("deploy/vehicles/tracked-30t.yaml")).read()
    b.check("mass_kg: 30000" in vehicle, "the vehicle file has mass_kg: 30000")
    b.write("tracked-30t.yaml", vehicle.replace("mass_kg: 30000", "mass_kg: -3"))
    scn = open(b.path("tests/station/late.yaml")).read()
    scn = scn.replace("../../deploy/vehicles/tracked-30t.yaml", "tracked-30t.yaml")
    bad_scn = b.write("bad-vehicle.yaml", scn)
    two_flywheels(b)
    b.station("left", "L")
    # 2. A station file whose physical inertia exceeds the vehicle's J_e share: the station
    #    rejects the parameters and names the field.
    b.station("right", "R", "--config", b.write("station-right.yaml", "physical_inertia_kgm2: 5000\n"),
              config=None)
    rc, v = b.verdict(b.master(bad_scn, "rj"))
    err = b.log("master")
    b.check(rc == 2 and "tracked-30t.yaml:" in err and "mass_kg" in err,
            "tb-master exits 2 naming file:line: mass_kg (exit %d: %s)" % (rc, err.strip().splitlines()[-1:]))
    st = b.wait_state(["left", "right"], ["idle"], 20)
    b.check(st is not None and st.get("last_command") is None,
            "both stations idle, no command published (%s)" % (st or {}).get("last_command"))
    rc, v = b.verdict(b.master("tests/station/late.yaml", "rj"))
    steps = v.get("steps", [{}])
    b.check(rc == 1 and steps[0].get("result") == "fail", "tb-master fails the configure (exit %d: %s)"
            % (rc, steps[0].get("reason")))
    st = b.wait_state(["right"], ["idle"], 10)
    right = b.side_status("right", st or {})
    a = alarm(right, "ALARM_PARAM_REJECTED")
    msg = (right or {}).get("message", "")
    b.check(right is not None and "equivalent_inertia_kgm2" in msg,
            "right: idle, message names the field: %r" % msg)
    b.check(a is not None and a["severity"] == "warn", "right: ALARM_PARAM_REJECTED (warn)")
    b.check(b.side_status("left", st) is not None and b.side_status("left", st)["state"] != "running",
            "left: not running")


def case_late_start(b):
    two_flywheels(b)
    b.recorder()
    b.station("left", "L")
    m = b.master("tests/station/late.yaml", "ls")
    # The master has published the vehicle and profile and sent CMD_CONFIGURE once the left
    # station has taken it.
    st = b.wait_state(["left"], ["configured", "ready"], 30)
    b.check(st is not None and st.get("vehicle_id") == "tracked-30t",
            "left configured, parameters published, right absent")
    b.check(b.side_status("right", st or {}) is None, "right not started yet")
    b.station("right", "R")
    rc, v = b.verdict(m)
    b.check(rc == 0 and v.get("verdict") == "pass", "the late station configures and runs: %s (exit %d)"
            % ([(x["name"], x["result"], x.get("reason")) for x in v.get("steps", [])], rc))
    b.check("configured vehicle tracked-30t" in b.log("station-right"),
            "right: configured from the durable parameters")


def case_restart_idle(b):
    two_flywheels(b)
    b.recorder()
    b.station("left", "L")
    b.station("right", "R")
    st = b.wait_state(["left", "right"], ["idle"], 30)
    b.check(st is not None, "both stations up and idle")
    b.stop("station-right", signal.SIGKILL)
    gone = b.wait_for("right station gone", lambda s: b.side_status("right", s) is None, 20)
    b.check(gone is not None, "right station seen gone after kill -9")
    b.station("right", "R", name="station-right-2")
    st = b.wait_state(["left", "right"], ["idle"], 30)
    b.check(st is not None, "right station back, idle")
    rc, v = b.verdict(b.master("tests/station/late.yaml", "ri"))
    b.check(rc == 0 and v.get("verdict") == "pass", "a run passes after the restart (exit %d: %s)"
            % (rc, [(x["name"], x["result"], x.get("reason")) for x in v.get("steps", [])]))
    b.check(b.wait_rows("SELECT count(*) FROM samples WHERE run_id = 'ri-r1' AND side = 1", n=1000),
            "the restarted station's samples are recorded (1 s at 1 kHz)")


def run_station(b, *args, config=None):
    cmd = [os.path.join(b.bin, "tb-station")] + list(args)
    if config is not None:
        cmd += ["--config", b.write("bad.yaml", config)]
    r = subprocess.run(cmd, capture_output=True, text=True, env=b.env, timeout=30)
    return r.returncode, r.stdout + r.stderr


def case_bad_input(b):
    bus = ["--side", "left", "--can", b.bus("X"), "--clock", "lockstep", "--no-rt",
           "--duration-s", "0.01"] + b.dds()
    # 60 % bus-load rule: 5 kHz needs 230 % of a 1 Mbit/s bus (docs/can.md).
    rc, out = run_station(b, *bus, "--rate-hz", "5000")
    b.check(rc == 2 and "control_rate_hz: 5000 Hz needs" in out and "60 %" in out,
            "5 kHz refused with exit 2 and the bus load: %r" % out.strip())
    rc, out = run_station(b, *bus, config="control_rate_hz: 5000\n")
    b.check(rc == 2 and "needs" in out, "5 kHz from the station file refused too (exit %d)" % rc)
    bad = [("control_rate_hz: 50\n", ":1: control_rate_hz: 50"),
           ("nodes: {master: 1, drive: 300}\n", ":1: nodes.drive: 300"),
           ("limits:\n  torque_nm: -5\n", ":2: limits.torque_nm: -5"),
           ("clock: sometimes\n", ":1: clock:"),
           ("rated_speed_rad_s: fast\n", ":1: rated_speed_rad_s:"),
           ("no_such_key: 1\n", ":1: no_such_key: unknown key")]
    for text, want in bad:
        rc, out = run_station(b, *bus, config=text)
        b.check(rc == 2 and ("bad.yaml" + want) in out, "%r: exit 2 with %r (%d: %r)"
                % (text.strip(), want, rc, out.strip()))
    # The test-only fault is refused unless asked for explicitly, and range-checked.
    rc, out = run_station(b, *bus, "--test-stall-writer-ms", "100")
    b.check(rc == 2 and "--allow-test-faults" in out, "--test-stall-writer-ms without "
            "--allow-test-faults: exit 2 (%d: %r)" % (rc, out.strip()))
    rc, out = run_station(b, *bus, "--test-stall-writer-ms", "0", "--allow-test-faults")
    b.check(rc == 2 and "1..60000" in out, "--test-stall-writer-ms 0: exit 2 with the range (%r)"
            % out.strip())
    rc, out = run_station(b, "--side", "up")
    b.check(rc == 2 and "--side" in out, "--side up: exit 2 (%r)" % out.strip())
    rc, out = run_station(b, "--help")
    b.check(rc == 0 and "Usage: tb-station" in out and "Test only" in out,
            "--help: exit 0 with usage, the test-only options marked")
    rc, out = run_station(b, "--side", "left", "--config", os.path.join(b.work, "none.yaml"))
    b.check(rc == 2 and "none.yaml" in out, "a missing station file: exit 2 naming it (%r)" % out.strip())


CASES = {"estop-race": case_estop_race, "torque": case_torque, "inertia": case_inertia, "road-load": case_road_load,
         "silent-node": case_silent_node, "bus-off": case_bus_off, "drive-fault": case_drive_fault,
         "stuck-sensor": case_stuck_sensor, "torque-spike": case_torque_spike,
         "overspeed": case_overspeed, "overtorque": case_overtorque,
         "master-lost": case_master_lost, "rejected": case_rejected, "late-start": case_late_start,
         "restart-idle": case_restart_idle, "tracking-error": case_tracking_error,
         "overruns": case_overruns, "ring-overflow": case_ring_overflow, "bad-input": case_bad_input}

if __name__ == "__main__":
    sys.exit(main(CASES))
