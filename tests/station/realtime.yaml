# SPDX-License-Identifier: Apache-2.0
# The real-time cases of test_station.py (overruns, ring-overflow): the left station in
# torque mode at 500 N·m on the flywheel rig (tb-benchsim --clock realtime; the flywheel
# gains about 0.18 rad/s²), the right side tests/master's stand-in station, 8 s of wall
# time. Warnings and missing samples pass (a sample ring overflow is a warning; its samples
# are gone); a controlled stop fails the run.
name: station-realtime
vehicle: ../../deploy/vehicles/tracked-30t.yaml
bench: ../../deploy/benches/flywheel.yaml
control_rate_hz: 1000
profiles:
  flat: {segments: [{length_m: 1000, grade_deg: 0}]}
steps:
  - {kind: configure}
  - {kind: wait_ready}
  - kind: run
    name: realtime
    mode: torque
    torque_setpoint_nm: 500
    duration_s: 8
    criteria: {min_sample_fraction: 0, max_alarm_severity: warn, max_missing_samples: 100000}
  - {kind: stop}
