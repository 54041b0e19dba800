# SPDX-License-Identifier: Apache-2.0
# The vehicle bench for the paper's longitudinal slope test (§5.3, Fig. 30): the driver
# holds a steady crawling speed (a PI on the sprocket speed, shifting by engine speed,
# braking on the descent)
# while the load stations put the road's grades on the sprockets. The driver's trace
# starts with the run. The trace and the driver's gains are CHOSEN, NOT FROM THE PAPER.
name: scenario-slope
description: 30 t vehicle, the driver holds 2.3 m/s over the slope profile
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
  driver: speed
  speed_trace: [[0, 0], [4, 8], [10000, 8]]     # sprocket rad/s: 8 rad/s is 2.3 m/s
  speed_driver: {kp_per_rad_s: 0.3, ki_per_rad: 0.1, upshift_rad_s: 240, downshift_rad_s: 110,
                 brake_max_nm: 30000}   # the service brake holds it on the descent
