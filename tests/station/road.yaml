# SPDX-License-Identifier: Apache-2.0
# Road-load mode on the vehicle bench driven by torque sources (deploy/benches/
# vehicle-random-torque.yaml, the paper's Fig. 12 input): both stations simulate the 30 t
# vehicle (J_e = 2723.6 kg·m², f = 0.05) for 4 s of station time on the flat; test_station.py
# checks the speed tracking and the vehicle model (eq. 6) in the recorded samples.
# The speed-error criterion is the paper's 2 km/h (§5.2) at R = 0.2857 m: 1.944 rad/s.
name: station-road
vehicle: ../../deploy/vehicles/tracked-30t.yaml
bench: ../../deploy/benches/vehicle-random-torque.yaml
control_rate_hz: 1000
profiles:
  flat: {segments: [{length_m: 1000, grade_deg: 0}]}
steps:
  - {kind: configure}
  - {kind: wait_ready}
  - kind: run
    name: road
    duration_s: 4
    timeout_s: 120  # wall clock (also stopped_within_s): lock-step under ASan on a loaded
                    # machine is slower than real time
    criteria: {max_speed_error_rad_s: 1.944, min_sample_fraction: 0, stopped_within_s: 120}
  - {kind: stop}
