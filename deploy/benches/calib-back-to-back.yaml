# SPDX-License-Identifier: Apache-2.0
# Electrical-inertia calibration rig for tb-calib (paper Fig. 13, §4.3): back-to-back.yaml
# with a finer encoder. The left end drives in torque control, the right end simulates an
# inertia by speed tracking; the right bench's true inertia is the paper's 523.96 kg m^2.
# CHOSEN, NOT FROM THE PAPER: a 22-bit encoder (4194304 counts/rev, e.g. an interpolated
# sin/cos encoder). With 65536 counts the 1 ms speed difference is quantised to 0.096 rad/s
# and the station's inertia mode on this rigid two-motor shaft falls into a limit cycle
# (docs/calibration.md); friction of the right end, sensor errors and drift as in
# back-to-back.yaml.
name: calib-back-to-back
description: left motor drives in torque control, right motor simulates an inertia (22-bit encoder)
rig: back-to-back
seed: 1
stations:
  both:
    motor: {a2_s2: 0.000743, a1_s: 0.00726, gain: 1.0, torque_max_nm: 40000}  # eq. 39
    torque_meter: {noise_sd_nm: 5.0, lsb_nm: 0.5, frame_period_s: 0.001}
    encoder: {counts_per_rev: 4194304, frame_period_s: 0.001}
    thermal:
      capacity_j_k: 2.0e5
      conductance_w_k: 20
      friction_per_k: -0.01
      motor_gain_per_k: 0.002
  left:
    bench: {inertia_kgm2: 507, friction: {viscous_nms_rad: 24}}
  right:
    bench: {inertia_kgm2: 523.96, friction: {viscous_nms_rad: 24}}
