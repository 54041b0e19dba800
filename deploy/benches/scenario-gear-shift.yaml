# SPDX-License-Identifier: Apache-2.0
# The vehicle bench for the paper's gear-shift test (§5.2, Fig. 29c, d): the 30 t vehicle
# shifts up from first to fifth under throttle, then coasts with the throttle lifted and
# shifts down to second. Each shift interrupts the sprocket torque while the clutch is
# open and gives a torque spike as it engages. The driver's scripts start with the run.
# The throttle and gear scripts are CHOSEN, NOT FROM THE PAPER (which shows the shifts,
# not the driver's inputs): downshifts come once the engine speed of the lower gear stays
# below its maximum.
name: scenario-gear-shift
description: 30 t vehicle, upshifts 1 to 5 under throttle, downshifts 5 to 2 coasting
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
  throttle_script: [[0, 0.3], [2, 0.7], [38, 0.7], [40, 0.05], [100, 0.05]]
  gear_script: [[0, 1], [5, 2], [10, 3], [15, 4], [20, 5], [48, 4], [56, 3], [62, 2]]
