# SPDX-License-Identifier: Apache-2.0
# Vehicle bench with plain torque sources on the sprockets: the random torque of Fig. 12.
#
# Each sprocket is driven by a band-limited random torque (tb_signal); the paper gives no
# spectrum for Fig. 12, so mean, RMS and bandwidth are CHOSEN, NOT FROM THE PAPER.
name: vehicle-random-torque
description: band-limited random torque on both sprockets (paper Fig. 12)
rig: vehicle
seed: 1
stations:
  both:
    torque_meter: {noise_sd_nm: 10.0, lsb_nm: 1.0}
vehicle:
  drive: torque
  sprocket: {inertia_kgm2: 8.9, friction: {viscous_nms_rad: 2, coulomb_nm: 50}}
  sources:
    left:  {kind: bandrand, mean_nm: 3000, rms_nm: 1000, f_min_hz: 0.05, bandwidth_hz: 2,
            n_sines: 64, seed: 11, fade_in_s: 1.0}
    right: {kind: bandrand, mean_nm: 3000, rms_nm: 1000, f_min_hz: 0.05, bandwidth_hz: 2,
            n_sines: 64, seed: 12, fade_in_s: 1.0}
