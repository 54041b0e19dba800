# SPDX-License-Identifier: Apache-2.0
# Electrical-inertia calibration as a bench scenario (Lv et al. 2019 §4.3, Fig. 13): the
# right station simulates J_set = 2227.84 kg m^2 (the 400 kg m^2 plate at 1:2.36) in inertia
# mode while the left station drives in torque mode with two torques, one run each, from
# rest through the 100..150 rpm window. `tb-calib analyse --db run.db --run <base>-r1
# --run <base>-r2 --window-rpm 100:150` gives J_s by eq. 47 from the recording
# (docs/calibration.md: 2227.79 kg m^2 from a lock-step run of scripts/run-scenario).
# CHOSEN, NOT FROM THE PAPER: the torques (accelerations of about 0.8 and 1.0 rad/s^2 for
# 2227.84 + 507 kg m^2 on the shaft, plus the left bench's friction near 18 rad/s), the
# run lengths (16 rad/s reached before the end), 60 s for the right station's controlled stop
# (it brakes the whole shaft at 2 rad/s^2 with the left drive off), 300 s of wall time per
# run (lock-step runs slower than real time on a loaded machine), the 22-bit encoder.
name: calib-electrical-2227
description: right station simulates 2227.84 kg m^2, left drives with two torques
vehicle: ../vehicles/tracked-30t.yaml
bench: ../benches/calib-back-to-back.yaml
control_rate_hz: 1000
profiles:
  flat: {segments: [{length_m: 10000, grade_deg: 0}]}
steps:
  - {kind: configure, profile: flat}
  - {kind: wait_ready, timeout_s: 10}
  - kind: run
    name: torque1
    duration_s: 22
    timeout_s: 300
    left: {mode: torque, torque_setpoint_nm: 2627.7}
    right: {mode: inertia, inertia_setpoint_kgm2: 2227.84}
    criteria: {max_alarm_severity: warn, min_sample_fraction: 0, stopped_within_s: 60}
  - {kind: configure, profile: flat}
  - {kind: wait_ready, timeout_s: 10}
  - kind: run
    name: torque2
    duration_s: 18
    timeout_s: 300
    left: {mode: torque, torque_setpoint_nm: 3174.5}
    right: {mode: inertia, inertia_setpoint_kgm2: 2227.84}
    criteria: {max_alarm_severity: warn, min_sample_fraction: 0, stopped_within_s: 60}
  - {kind: stop}
