# SPDX-License-Identifier: Apache-2.0
# The vehicle bench for the paper's load test (§5.2, Fig. 29b): the 30 t vehicle starts in
# first gear, shifts up to third and then drives at a steady part throttle, so that in
# third gear it accelerates uniformly against the simulated road (f = 0.05). The driver's
# scripts start with the run (tb-benchsim --driver-start run). The throttle and gear
# script are CHOSEN, NOT FROM THE PAPER (which gives the manoeuvre, not the inputs): they
# give about 5900 N·m at the sprockets in third gear, near the paper's 5928.03 N·m.
name: scenario-load-test
description: 30 t vehicle, first to third gear, then steady part throttle in third
rig: vehicle
seed: 1
stations:
  both:
    thermal:                   # drift on (docs/plant.md): a warm bench (friction 0.8x,
      capacity_j_k: 5.0e4      # motor gain 1.04x at 40 °C) that goes on warming with the
      conductance_w_k: 20      # bench friction's heat; CHOSEN, not from the paper
      initial_c: 40
      friction_per_k: -0.01
      motor_gain_per_k: 0.002
    torque_meter: {noise_sd_nm: 10.0, lsb_nm: 1.0}
    encoder: {counts_per_rev: 1048576}   # a 2^20-count (interpolated sin/cos) bench encoder
vehicle:
  drive: engine
  driver: throttle
  throttle_script: [[0, 0.2], [2, 0.3], [100, 0.3]]
  gear_script: [[0, 1], [3, 2], [7, 3]]
