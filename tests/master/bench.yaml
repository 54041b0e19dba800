# SPDX-License-Identifier: Apache-2.0
# tb-master on the real stations and the bench simulator (lock-step): a load run on the
# flat, a profile change, a second run on the §5.3 slope profile. Both end by time: the
# bench file has no driver script, so how far the vehicle gets is not ours to test here.
# The speed-error limit is the paper's 2 km/h (§5.2) at R = 0.2857 m: 1.944 rad/s. The
# sample-fraction check is off: in lock-step the station time is not wall time.
name: master-bench-test
vehicle: ../../deploy/vehicles/tracked-30t.yaml
bench: ../../deploy/benches/vehicle.yaml
control_rate_hz: 1000
profiles:
  flat: {segments: [{length_m: 1000, grade_deg: 0}]}
  slope: ../../deploy/profiles/paper-5.3-slope.yaml
steps:
  - {kind: configure, profile: flat}
  - {kind: wait_ready}
  - kind: run
    name: load
    duration_s: 3
    criteria: {max_speed_error_rad_s: 1.944, min_sample_fraction: 0, max_alarm_severity: warn}
  - {kind: change_profile, profile: slope}
  - {kind: wait_ready}
  - kind: run
    name: slope
    duration_s: 2
    criteria: {max_speed_error_rad_s: 1.944, min_sample_fraction: 0}
  - {kind: stop}
