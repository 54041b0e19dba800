# SPDX-License-Identifier: Apache-2.0
# Electrical-inertia calibration table (tb-calib electrical; docs/calibration.md).
id: cal-b2b-sim-2
basic_inertia_kgm2: 523.65708099999995
points:
  - {setpoint_kgm2: 1000, measured_kgm2: 1000.001884724735}  # J_a deviation +0.000 %
  - {setpoint_kgm2: 1200, measured_kgm2: 1200.0407347150481}  # J_a deviation +0.006 %
  - {setpoint_kgm2: 1500, measured_kgm2: 1500.0826688747327}  # J_a deviation +0.008 %
  - {setpoint_kgm2: 2000, measured_kgm2: 2000.0081166292857}  # J_a deviation +0.001 %
  - {setpoint_kgm2: 3000, measured_kgm2: 2999.9711794472973}  # J_a deviation -0.001 %
  - {setpoint_kgm2: 5000, measured_kgm2: 5000.1800539582273}  # J_a deviation +0.004 %
  - {setpoint_kgm2: 10000, measured_kgm2: 9999.9359061927862}  # J_a deviation -0.001 %
  - {setpoint_kgm2: 20000, measured_kgm2: 19999.786319767543}  # J_a deviation -0.001 %
  - {setpoint_kgm2: 30000, measured_kgm2: 29999.565438110501}  # J_a deviation -0.001 %
