#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
# tb-station as a process against tb-benchsim in lock-step on the udpbus: each mode, each
# fault, rejected parameters, late start, restart while idle, refused configurations.
"""Usage: test_station.py BIN_DIR SOURCE_DIR CASE  (docs/station.md, Tests)"""
import sys

from stationtest import alarm, linear_fit, main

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
    b.benchsim("deploy/benches/back-to-back.yaml", {"left": "L", "right": "R"})
    rc, v = run_scenario(b, "tests/station/inertia.yaml", "in", [("left", "L", ()), ("right", "R", ())])
    b.check(rc == 0 and v.get("verdict") == "pass", "tb-master passes the inertia run (exit %d)" % rc)
    b.check(b.wait_rows("SELECT count(*) FROM samples WHERE run_id = 'in-r1' AND seq = 3000", n=2),
            "both sides recorded through 3 s")
    rows = samples(b, 1, "in-r1", 500, 3000)
    alpha, w_mean = linear_fit([r[0] / RATE for r in rows], [r[1] for r in rows])
    t_mean = sum(r[2] for r in rows) / len(rows)
    b.check(alpha > 1.0, "right: the shaft accelerates (α %.4f rad/s²)" % alpha)
    # The right station makes its end behave as J_sim: J_sim α = T_meas (the meter between the
    # two ends). Least-squares α over 0.5..3 s; 2 %: the meter swings by ±3 kN·m around its
    # mean as the inertia loop answers the 0.096 rad/s encoder steps (docs/station.md, Tests).
    expect = abs(t_mean) / 2000.0
    b.check(abs(alpha / expect - 1) < 0.02,
            "right: α %.4f = |T_meas| / J_sim %.4f within 2 %%" % (alpha, expect))
    # The whole shaft: (J_left + J_sim) α = T_left − 24 ω (left bench, eq. 40), 2 % as above.
    whole = (10000 - 24 * w_mean) / (507 + 2000)
    b.check(abs(alpha / whole - 1) < 0.02,
            "shaft: α %.4f = (T − 24 ω) / (507 + J_sim) %.4f within 2 %%" % (alpha, whole))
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
    j_share = 2723.6 / 2  # J_e (eq. 34) split by left_share 0.5, nothing physical on the shaft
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


CASES = {"torque": case_torque, "inertia": case_inertia, "road-load": case_road_load}

if __name__ == "__main__":
    sys.exit(main(CASES))
