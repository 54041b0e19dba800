# SPDX-License-Identifier: Apache-2.0
# Longitudinal slope passability test of Lv et al. 2019 §5.3 (Fig. 30): the 30 t vehicle
# climbs from 4 to 20 degrees and descends from 20 to 2 degrees, f = 0.05.
#
# From the paper: vehicle, f = 0.05, the grade ranges, five evaluated areas with a mean
# road-slope moment of 11528 Nm against 11573 Nm measured (0.39 %).
# CHOSEN, NOT FROM THE PAPER: the segment layout (deploy/profiles/paper-5.3-slope.yaml),
# the 1 kHz rate, the run to 350 m of the 360 m road within 180 s, and the five areas:
# the middle 15 m of the five climbing segments (5 m clear of each grade break, more than
# the 4 m track contact, so the body inclination has settled). The paper does not say
# which areas it took; tb-report compares the measured load with the model's road torque
# in each, as the paper does.
name: paper-5.3-slope
description: 30 t vehicle, climb 4..20 deg, descend 20..2 deg, f = 0.05
vehicle: ../vehicles/tracked-30t.yaml
bench: ../benches/scenario-slope.yaml
control_rate_hz: 1000
profiles:
  slope: ../profiles/paper-5.3-slope.yaml
steps:
  - {kind: configure, profile: slope}
  - {kind: wait_ready, timeout_s: 10}
  - kind: run
    name: slope
    mode: road_load
    distance_m: 350
    duration_s: 180
    criteria:
      min_distance_m: 350
      speed_error_skip_s: 1
  - {kind: stop}
report:
  analysis: slope_test
  windows:
    - {name: up-4deg, run: slope, from_m: 35, to_m: 50}
    - {name: up-8deg, run: slope, from_m: 60, to_m: 75}
    - {name: up-12deg, run: slope, from_m: 85, to_m: 100}
    - {name: up-16deg, run: slope, from_m: 110, to_m: 125}
    - {name: up-20deg, run: slope, from_m: 135, to_m: 150}
  thresholds:
    max_error_pct: 1.0
