# SPDX-License-Identifier: Apache-2.0
# Driving torque at the sprockets against time for paper-5.3-slope.yaml with tracked-30t.
# CHOSEN, NOT FROM THE PAPER (which shows only its measured curves, Fig. 30): accelerate
# to about 18 km/h on the run-in, then give on each segment the torque that holds the
# speed there, R m g (sin θ + f cos θ) + 300 Nm, changing over 0.8 s around the time the
# vehicle reaches each grade break at 5 m/s; negative values on the descent are braking.
# Open loop, so the speed drifts (10..25 km/h); the vehicle passes the whole profile in
# about 80 s. Linear between points, the last value held.
name: torque-paper-5.3
points:
  - {t_s: 0.0, torque_nm: 0}
  - {t_s: 1.0, torque_nm: 10500}
  - {t_s: 8.2, torque_nm: 10500}
  - {t_s: 8.7, torque_nm: 4504}
  - {t_s: 10.3, torque_nm: 4504}
  - {t_s: 11.1, torque_nm: 10359}
  - {t_s: 15.3, torque_nm: 10359}
  - {t_s: 16.1, torque_nm: 16165}
  - {t_s: 20.3, torque_nm: 16165}
  - {t_s: 21.1, torque_nm: 21894}
  - {t_s: 25.3, torque_nm: 21894}
  - {t_s: 26.1, torque_nm: 27517}
  - {t_s: 30.3, torque_nm: 27517}
  - {t_s: 31.1, torque_nm: 33008}
  - {t_s: 35.3, torque_nm: 33008}
  - {t_s: 36.1, torque_nm: 4504}
  - {t_s: 41.3, torque_nm: 4504}
  - {t_s: 42.1, torque_nm: -24507}
  - {t_s: 46.3, torque_nm: -24507}
  - {t_s: 47.1, torque_nm: -17401}
  - {t_s: 51.3, torque_nm: -17401}
  - {t_s: 52.1, torque_nm: -10160}
  - {t_s: 56.3, torque_nm: -10160}
  - {t_s: 57.1, torque_nm: -2840}
  - {t_s: 61.3, torque_nm: -2840}
  - {t_s: 62.1, torque_nm: 1567}
  - {t_s: 66.3, torque_nm: 1567}
  - {t_s: 67.1, torque_nm: 4504}
