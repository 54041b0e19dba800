# SPDX-License-Identifier: Apache-2.0
# Standard-inertia calibration rig (paper Fig. 14, §4.1): left station drives the flywheel box.
#
# The 400 kg m^2 plate set through the 1:2.36 gearbox is 400 * 2.36^2 = 2227.84 kg m^2 at
# the station's shaft (the paper's Fig. 16 case). Change plate_inertia_kgm2 (50..1000) and
# gear_ratio (2.36 or 6.48) for the other cases: 750 @ 2.36 -> 4177.2, 250 @ 6.48 -> 10497.6.
# CHOSEN, NOT FROM THE PAPER: the flywheel bearing friction and the sensor errors.
name: flywheel-400-2.36
description: left station in torque control on the standard flywheel box
rig: flywheel
seed: 1
stations:
  left:
    motor: {a2_s2: 0.000743, a1_s: 0.00726, gain: 1.0, torque_max_nm: 40000}  # eq. 39
    reducer: {ratio: 1.0, efficiency: 1.0}
    bench:
      inertia_kgm2: 507                                                       # eq. 40
      friction: {viscous_nms_rad: 24, coulomb_nm: 0}                          # eq. 40
    torque_meter: {noise_sd_nm: 5.0, offset_nm: 0.0, lsb_nm: 0.5, frame_period_s: 0.001}
    encoder: {noise_sd_rad: 0.0, counts_per_rev: 65536, frame_period_s: 0.001}
flywheel:
  plate_inertia_kgm2: 400
  gear_ratio: 2.36
  friction: {viscous_nms_rad: 0.5, coulomb_nm: 20}
