# SPDX-License-Identifier: Apache-2.0
# The vehicle bench (paper Fig. 1): the tested 30 t tracked vehicle drives both load stations.
#
# Stations: eq. 39 motor (unity DC gain) and eq. 40 mechanics (J = 507, B = 24 at the
# sprocket side). The vehicle's engine, gearbox and clutch are CHOSEN, NOT FROM THE PAPER
# (the paper gives none): a ~500 kW diesel, six gears, final drive 8, which reach the
# paper's 58.85 km/h (Table 2) at R = 0.2857 m near 2600 r/min in sixth. The vehicle's
# road inertia (J_e = 2723.6 kg m^2) is not here: the load stations simulate it.
name: vehicle-30t
description: 30 t tracked vehicle on both stations, engine with six-speed gearbox
rig: vehicle
seed: 1
stations:
  both:
    motor: {a2_s2: 0.000743, a1_s: 0.00726, gain: 1.0, torque_max_nm: 40000}  # eq. 39
    reducer: {ratio: 1.0, efficiency: 1.0}
    bench:
      inertia_kgm2: 507                                                       # eq. 40
      friction: {viscous_nms_rad: 24, coulomb_nm: 0}                          # eq. 40
    shaft: {stiffness_nm_rad: 0}      # rigid; set e.g. 2e6, 500, 0.002 for a cardan shaft
    thermal:
      capacity_j_k: 2.0e5
      conductance_w_k: 20
      friction_per_k: -0.01
      motor_gain_per_k: 0.002
    torque_meter: {noise_sd_nm: 10.0, lsb_nm: 1.0, frame_period_s: 0.001}
    encoder: {noise_sd_rad: 0.0, counts_per_rev: 65536, frame_period_s: 0.001}
vehicle:
  drive: engine
  driver: throttle
  sprocket:
    inertia_kgm2: 8.9          # the drive wheel (sprocket with hub) of tracked-30t.yaml, in J_e
    friction: {viscous_nms_rad: 2, coulomb_nm: 50}
  engine:
    inertia_kgm2: 3
    full_load_nm: [[30, 0], [73.3, 1500], [104.7, 1800], [146.6, 2300], [188.5, 2400],
                   [230.4, 2200], [272.3, 1800]]   # nothing below 30 rad/s: it stalls
    drag_nms_rad: 0.5
    idle_speed_rad_s: 73.3        # 700 r/min
    idle_gain_per_rad_s: 0.05
    max_speed_rad_s: 272.3        # 2600 r/min
    initial_speed_rad_s: 73.3
  gearbox:
    ratios: [3.5, 2.2, 1.5, 1.0, 0.75, 0.6]
    final_drive_ratio: 8
    efficiency: 0.95
    initial_gear: 1
  clutch: {capacity_nm: 3600, slip_ref_rad_s: 1.0, release_s: 0.15, pause_s: 0.2, engage_s: 0.3}
  speed_driver: {kp_per_rad_s: 0.2, ki_per_rad: 0.05, upshift_rad_s: 240, downshift_rad_s: 110}
