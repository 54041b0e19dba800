# SPDX-License-Identifier: Apache-2.0
# Electrical-inertia calibration table (tb-calib electrical; docs/calibration.md).
id: cal-b2b-sim-3
basic_inertia_kgm2: 523.18876720000003
points:
  - {setpoint_kgm2: 1000, measured_kgm2: 999.98826518659769}  # J_a deviation -0.002 %
  - {setpoint_kgm2: 1200, measured_kgm2: 1200.0418548047967}  # J_a deviation +0.006 %
  - {setpoint_kgm2: 1500, measured_kgm2: 1500.0544177875811}  # J_a deviation +0.006 %
  - {setpoint_kgm2: 2000, measured_kgm2: 2000.0346216798496}  # J_a deviation +0.002 %
  - {setpoint_kgm2: 3000, measured_kgm2: 2999.9758632706062}  # J_a deviation -0.001 %
  - {setpoint_kgm2: 5000, measured_kgm2: 5000.1595810337876}  # J_a deviation +0.004 %
  - {setpoint_kgm2: 10000, measured_kgm2: 9999.9463981319932}  # J_a deviation -0.001 %
  - {setpoint_kgm2: 20000, measured_kgm2: 19999.857100880839}  # J_a deviation -0.001 %
  - {setpoint_kgm2: 30000, measured_kgm2: 29999.48428975042}  # J_a deviation -0.002 %
