# SPDX-License-Identifier: Apache-2.0
# Basic-inertia calibration rig (paper Fig. 20, §4.2): driving end in torque control, the
# calibrated end powered off.
#
# The simulated true basic inertia is 523.96 kg m^2, the paper's calibrated value (512 by
# design). The paper drives 1500 and 1620 N m and reads 1.79 and 2.02 rad/s^2 at
# 150..200 r/min; the calibration method must give back this value.
name: basic-inertia
description: left end drives in torque control, right end unpowered
rig: back-to-back
seed: 1
stations:
  both:
    thermal:                   # drift on (docs/plant.md): a warm bench (friction 0.8x,
      capacity_j_k: 5.0e4      # motor gain 1.04x at 40 °C) that goes on warming with the
      conductance_w_k: 20      # bench friction's heat; CHOSEN, not from the paper
      initial_c: 40
      friction_per_k: -0.01
      motor_gain_per_k: 0.002
    torque_meter: {noise_sd_nm: 2.0, lsb_nm: 0.5, frame_period_s: 0.001}
    encoder: {counts_per_rev: 65536, frame_period_s: 0.001}
  left:
    bench: {inertia_kgm2: 507, friction: {viscous_nms_rad: 24}}
  right:
    powered: false
    bench: {inertia_kgm2: 523.96, friction: {viscous_nms_rad: 24}}
