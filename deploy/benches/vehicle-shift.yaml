# SPDX-License-Identifier: Apache-2.0
# Vehicle bench driving itself through upshifts, for the paper's load and shift test (§5.2).
#
# The throttle and gear scripts replace the driver inputs: steady throttle with an upshift
# every 5 s. Each shift interrupts the sprocket torque while the clutch is open; the engine,
# faster than the new gear's input shaft, then gives a torque spike as it engages
# (Fig. 29c). The script values are CHOSEN, NOT FROM THE PAPER.
name: vehicle-shift
description: the vehicle bench with a throttle script and upshifts every 5 s
rig: vehicle
seed: 1
stations:
  both:
    torque_meter: {noise_sd_nm: 10.0, lsb_nm: 1.0}
vehicle:
  drive: engine
  driver: throttle
  throttle_script: [[0, 0.3], [2, 0.7], [30, 0.7]]
  gear_script: [[0, 1], [5, 2], [10, 3], [15, 4], [20, 5]]
