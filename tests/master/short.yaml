# SPDX-License-Identifier: Apache-2.0
# A short scenario for the tb-master integration test: two runs with a profile change.
name: master-test
description: two short runs on the stand-in stations
vehicle: ../../deploy/vehicles/tracked-30t.yaml
bench: ../../deploy/benches/vehicle.yaml
control_rate_hz: 1000
profiles:
  flat: {segments: [{length_m: 1000, grade_deg: 0}]}
  slope: ../../deploy/profiles/paper-5.3-slope.yaml
steps:
  - {kind: configure, profile: flat, timeout_s: 5}
  - {kind: wait_ready, timeout_s: 5}
  - kind: run
    name: first
    duration_s: 2
    criteria: {max_speed_error_rad_s: 0.2, min_sample_fraction: 0.9}
  - {kind: change_profile, profile: slope, timeout_s: 5}
  - {kind: wait_ready, timeout_s: 5}
  - {kind: run, name: second, distance_m: 3, duration_s: 10, criteria: {min_distance_m: 3}}
  - {kind: pause, duration_s: 0.3}
  - {kind: stop}
