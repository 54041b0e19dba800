# SPDX-License-Identifier: Apache-2.0
# Shift performance test of Lv et al. 2019 §5.2 (Fig. 29a, c, d): the 30 t vehicle
# accelerates on a flat road through its gears, f = 0.05; the stations must keep the
# speed error within 2 km/h through every up- and downshift.
#
# From the paper: vehicle, f = 0.05, flat road, "the maximum speed error is controlled
# within 2 km/h" (2 / 3.6 / 0.2857 = 1.944 rad/s at the sprocket).
# CHOSEN, NOT FROM THE PAPER: the 1 kHz rate, the 70 s run, the shift windows (the
# driver of deploy/benches/scenario-gear-shift.yaml shifts up until 20 s and down from
# 48 s; tb-report finds the shifts in the data, the windows bound where
# it looks) and the settling limit of 1.5 s after a shift.
name: paper-5.2-gear-shift
description: 30 t vehicle, flat road, shifts up and down; speed error within 2 km/h
vehicle: ../vehicles/tracked-30t.yaml
bench: ../benches/scenario-gear-shift.yaml
control_rate_hz: 1000
profiles:
  flat-10km: {segments: [{length_m: 10000, grade_deg: 0}]}
steps:
  - {kind: configure, profile: flat-10km}
  - {kind: wait_ready, timeout_s: 10}
  - kind: run
    name: shifts
    mode: road_load
    duration_s: 70
    criteria:
      max_speed_error_rad_s: 1.944
      speed_error_skip_s: 1
  - {kind: stop}
report:
  analysis: gear_shift
  windows:
    - {name: upshifts, run: shifts, from_s: 0, to_s: 40}
    - {name: downshifts, run: shifts, from_s: 40, to_s: 70}
  thresholds:
    max_speed_error_km_h: 2.0
    max_settle_s: 1.5
