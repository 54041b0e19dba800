# SPDX-License-Identifier: Apache-2.0
# Longitudinal slope passability test of Lv et al. 2019 §5.3: up from 4 to 20 degrees,
# then down from 20 to 2 degrees.
#
# From the paper: only the grade ranges (climb 4..20 deg, descent 20..2 deg).
# CHOSEN, NOT FROM THE PAPER: the segment lengths and the intermediate grades (4, 8, 12,
# 16, 20 deg up; 20, 15, 10, 5, 2 deg down), the flat run-in, the 30 m plateau between
# climb and descent, and the flat run-out. Every inner segment is longer than the 4 m
# track contact of deploy/vehicles/tracked-30t.yaml, as the model requires.
name: paper-5.3-slope
segments:
  - {length_m: 30, grade_deg: 0}    # run-in
  - {length_m: 25, grade_deg: 4}    # climb
  - {length_m: 25, grade_deg: 8}
  - {length_m: 25, grade_deg: 12}
  - {length_m: 25, grade_deg: 16}
  - {length_m: 25, grade_deg: 20}
  - {length_m: 30, grade_deg: 0}    # plateau (crest at each end)
  - {length_m: 25, grade_deg: -20}  # descent
  - {length_m: 25, grade_deg: -15}
  - {length_m: 25, grade_deg: -10}
  - {length_m: 25, grade_deg: -5}
  - {length_m: 25, grade_deg: -2}
  - {length_m: 50, grade_deg: 0}    # run-out
