# SPDX-License-Identifier: Apache-2.0
# Load test of Lv et al. 2019 §5.2: the 30 t tracked vehicle on a flat road with road
# resistance coefficient f = 0.05 (road moment 4204 Nm), both stations in road-load mode.
#
# From the paper: the vehicle (J_e = 2723.6 kg m^2, eq. 34), f = 0.05, the flat road, and
# the check of a fixed-gear window of uniform acceleration a = 0.63 rad/s^2:
# T = 4204 + 2723.6 x 0.63 = 5928.03 Nm, measured 5957.2 Nm (0.49 %), "within 1 %".
# CHOSEN, NOT FROM THE PAPER: the 1 kHz control rate, the 30 s run, the 10 km road, the
# window's place in the run (the driver of deploy/benches/scenario-load-test.yaml is in
# third gear from 7 s and gives about 5900 N·m there), the speed-error limit of the run (the paper's 2 km/h of
# §5.2 at R = 0.2857 m: 2 / 3.6 / 0.2857 = 1.944 rad/s).
name: paper-5.2-load-test
description: 30 t vehicle, flat road, f = 0.05; load-simulation error in a fixed gear
vehicle: ../vehicles/tracked-30t.yaml
bench: ../benches/scenario-load-test.yaml
control_rate_hz: 1000
profiles:
  flat-10km: {segments: [{length_m: 10000, grade_deg: 0}]}
steps:
  - {kind: configure, profile: flat-10km}
  - {kind: wait_ready, timeout_s: 10}
  - kind: run
    name: load
    mode: road_load
    duration_s: 30
    criteria:
      max_alarm_severity: warn
      running_within_s: 3
      min_sample_fraction: 0.95
      max_missing_samples: 0
      max_speed_error_rad_s: 1.944
      speed_error_skip_s: 1
  - {kind: stop}
report:
  analysis: load_test
  windows:
    - {name: fixed-gear, run: load, from_s: 9, to_s: 13, expected_torque_nm: 5928.03}
  thresholds:
    max_error_pct: 1.0
