# SPDX-License-Identifier: Apache-2.0
# A long road-load run on the vehicle bench (engine at idle) for the fault cases of test_station.py: the
# fault (tb-benchsim --faults, simulated time) or the limit in a test station file ends it
# long before its 30 s, and tb-master's verdict is fail at the run step.
name: station-fault
vehicle: ../../deploy/vehicles/tracked-30t.yaml
bench: ../../deploy/benches/vehicle.yaml
control_rate_hz: 1000
profiles:
  flat: {segments: [{length_m: 10000, grade_deg: 0}]}
steps:
  - {kind: configure}
  - {kind: wait_ready}
  - kind: run
    name: until-fault
    duration_s: 30
    criteria: {min_sample_fraction: 0}
  - {kind: stop}
