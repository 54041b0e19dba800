# SPDX-License-Identifier: Apache-2.0
# A long torque-mode run (10 kN·m) on the flywheel rig for the overspeed and overtorque
# cases of test_station.py: a limit in a test station file ends it long before its 60 s.
name: station-fault-torque
vehicle: ../../deploy/vehicles/tracked-30t.yaml
bench: ../../deploy/benches/flywheel.yaml
control_rate_hz: 1000
profiles:
  flat: {segments: [{length_m: 1000, grade_deg: 0}]}
steps:
  - {kind: configure}
  - {kind: wait_ready}
  - kind: run
    name: until-fault
    mode: torque
    torque_setpoint_nm: 10000
    duration_s: 60
    criteria: {min_sample_fraction: 0}
  - {kind: stop}
