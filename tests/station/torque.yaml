# SPDX-License-Identifier: Apache-2.0
# Torque mode on the standard-inertia flywheel rig (deploy/benches/flywheel.yaml, paper §4.1):
# both stations in torque control at 10 kN·m for 2 s of station time, each on a flywheel of
# its own (two tb-benchsim processes); test_station.py checks α = (T − friction) / J_eq.
name: station-torque
vehicle: ../../deploy/vehicles/tracked-30t.yaml
bench: ../../deploy/benches/flywheel.yaml
control_rate_hz: 1000
profiles:
  flat: {segments: [{length_m: 1000, grade_deg: 0}]}
steps:
  - {kind: configure}
  - {kind: wait_ready}
  - kind: run
    name: torque
    mode: torque
    torque_setpoint_nm: 10000
    duration_s: 2
    timeout_s: 120  # wall clock (also stopped_within_s): lock-step under ASan on a loaded
                    # machine is slower than real time
    criteria: {min_sample_fraction: 0, stopped_within_s: 120}
  - {kind: stop}
