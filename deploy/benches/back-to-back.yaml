# SPDX-License-Identifier: Apache-2.0
# Electrical-inertia calibration rig (paper Fig. 13, §4.3): two motors on one shaft.
#
# The left end is the driving motor in torque control (it imposes the preset load); the
# right end is the station under test, simulating an inertia by speed tracking. The right
# bench's true inertia is the basic inertia the paper calibrates, 523.96 kg m^2 (§4.2).
# CHOSEN, NOT FROM THE PAPER: friction of the right end (the paper gives eq. 40 only for
# the load station), the sensor errors and the temperature drift.
name: back-to-back
description: left motor drives in torque control, right motor simulates an inertia
rig: back-to-back
seed: 1
stations:
  both:
    motor: {a2_s2: 0.000743, a1_s: 0.00726, gain: 1.0, torque_max_nm: 40000}  # eq. 39
    torque_meter: {noise_sd_nm: 5.0, lsb_nm: 0.5, frame_period_s: 0.001}
    encoder: {counts_per_rev: 65536, frame_period_s: 0.001}
    thermal:
      capacity_j_k: 2.0e5       # B w^2 = 9.6 kW at 20 rad/s heats it by about 3 K a minute
      conductance_w_k: 20
      friction_per_k: -0.01     # oil thins as it warms: friction falls 1 % per K
      motor_gain_per_k: 0.002
  left:
    bench: {inertia_kgm2: 507, friction: {viscous_nms_rad: 24}}
  right:
    bench: {inertia_kgm2: 523.96, friction: {viscous_nms_rad: 24}}
