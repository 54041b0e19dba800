# SPDX-License-Identifier: Apache-2.0
# The vehicle bench for the paper's acceleration tests (§5.4, Table 2): in run k of the
# scenario the driver follows speed trace k, a ramp from rest at the band's average
# acceleration through its speed band (Table 2's minimum and maximum speed and time), then
# holds the band's top speed. The driver is a PI on the sprocket speed with automatic
# shifts; its gear changes interrupt the torque as on the real vehicle. The traces follow
# from Table 2 (speeds, times) at R = 0.2857 m; the ramp shape and the driver's gains are
# CHOSEN, NOT FROM THE PAPER (which gives the results of its driver, not its inputs).
name: scenario-acceleration
description: 30 t vehicle, one acceleration run per Table 2 band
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
  speed_driver: {kp_per_rad_s: 0.4, ki_per_rad: 0.2, upshift_rad_s: 240, downshift_rad_s: 110}
  run_speed_traces:
    - {trace: [[0, 0], [2, 0], [10.118, 8.828], [1000, 8.828]]}   # band 1: 3.32..9.08 km/h in 5.15 s, 1.087 rad/s²
    - {trace: [[0, 0], [2, 0], [11.039, 13.145], [1000, 13.145]]}   # band 2: 4.65..13.52 km/h in 5.93 s, 1.454 rad/s²
    - {trace: [[0, 0], [2, 0], [11.626, 19.650], [1000, 19.650]]}   # band 3: 5.85..20.21 km/h in 6.84 s, 2.041 rad/s²
    - {trace: [[0, 0], [2, 0], [13.929, 28.118], [1000, 28.118]]}   # band 4: 7.1..28.92 km/h in 9.0 s, 2.357 rad/s²
    - {trace: [[0, 0], [2, 0], [20.869, 39.853], [1000, 39.853]]}   # band 5: 7.84..40.99 km/h in 15.26 s, 2.112 rad/s²
    - {trace: [[0, 0], [2, 0], [40.414, 57.218], [1000, 57.218]]}   # band 6: 5.46..58.85 km/h in 34.85 s, 1.490 rad/s²
