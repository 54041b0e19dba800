# SPDX-License-Identifier: Apache-2.0
# E-stop race case of test_station.py: a torque run long enough (60 s of station time) for
# the test to e-stop it from outside, on the flywheel rigs (one tb-benchsim per station).
name: station-estop
vehicle: ../../deploy/vehicles/tracked-30t.yaml
bench: ../../deploy/benches/flywheel.yaml
control_rate_hz: 1000
profiles:
  flat: {segments: [{length_m: 1000, grade_deg: 0}]}
steps:
  - {kind: configure, timeout_s: 40}
  - {kind: wait_ready, timeout_s: 20}
  - kind: run
    name: long
    mode: torque
    torque_setpoint_nm: 500
    duration_s: 60
    criteria: {min_sample_fraction: 0}
  - {kind: stop}
