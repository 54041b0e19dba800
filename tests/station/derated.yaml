# SPDX-License-Identifier: Apache-2.0
# The tracking-error case of test_station.py: the vehicle bench with plain torque sources
# (deploy/benches/vehicle-random-torque.yaml) at zero, and the left motor derated to
# 1 kN·m (the plant's torque_max_nm; the station still believes in its 40 kN·m). An extra
# torque on the left sprocket (tb-benchsim --faults torque-spike, a few seconds long) then
# accelerates the left bench far faster than the simulated vehicle would go, and the
# motor cannot hold it back: the speed error grows past limits.tracking_rad_s.
name: derated-left
description: vehicle bench, torque sources at zero, left motor limited to 1 kN·m
rig: vehicle
seed: 1
stations:
  both:
    torque_meter: {noise_sd_nm: 10.0, lsb_nm: 1.0}
  left:
    motor: {torque_max_nm: 1000}
vehicle:
  drive: torque
  sprocket: {inertia_kgm2: 15, friction: {viscous_nms_rad: 2, coulomb_nm: 50}}
  sources:
    left: {kind: input}
    right: {kind: input}
