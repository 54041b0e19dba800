# SPDX-License-Identifier: Apache-2.0
# Inertia mode on the electrical-inertia rig (deploy/benches/calib-back-to-back.yaml, paper
# §4.3, 22-bit encoder: inertia mode needs a fine speed signal, docs/calibration.md): the left
# motor drives 10 kN·m in torque control, the right station simulates 2000 kg·m² for 3 s of
# station time; test_station.py checks α = T_measured / J_sim on the right.
name: station-inertia
vehicle: ../../deploy/vehicles/tracked-30t.yaml
bench: ../../deploy/benches/calib-back-to-back.yaml
control_rate_hz: 1000
profiles:
  flat: {segments: [{length_m: 1000, grade_deg: 0}]}
steps:
  - {kind: configure}
  - {kind: wait_ready}
  - kind: run
    name: inertia
    left: {mode: torque, torque_setpoint_nm: 10000}
    right: {mode: inertia, inertia_setpoint_kgm2: 2000}
    duration_s: 3
    timeout_s: 120  # wall clock (also stopped_within_s): lock-step under ASan on a loaded
                    # machine is slower than real time
    criteria: {min_sample_fraction: 0, stopped_within_s: 120}
  - {kind: stop}
