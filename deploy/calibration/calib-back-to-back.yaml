# SPDX-License-Identifier: Apache-2.0
# Electrical-inertia calibration table (tb-calib electrical; docs/calibration.md).
id: cal-b2b-sim-3
basic_inertia_kgm2: 523.18876720000003
points:
  - {setpoint_kgm2: 1000, measured_kgm2: 1000.0049442491415}  # J_a deviation +0.001 %
  - {setpoint_kgm2: 1200, measured_kgm2: 1200.0763703529944}  # J_a deviation +0.011 %
  - {setpoint_kgm2: 1500, measured_kgm2: 1500.0855158130773}  # J_a deviation +0.009 %
  - {setpoint_kgm2: 2000, measured_kgm2: 2000.0241108486398}  # J_a deviation +0.002 %
  - {setpoint_kgm2: 3000, measured_kgm2: 3000.0275854256902}  # J_a deviation +0.001 %
  - {setpoint_kgm2: 5000, measured_kgm2: 5000.2561015341144}  # J_a deviation +0.006 %
  - {setpoint_kgm2: 10000, measured_kgm2: 10000.374018503182}  # J_a deviation +0.004 %
  - {setpoint_kgm2: 20000, measured_kgm2: 20001.122387773332}  # J_a deviation +0.006 %
  - {setpoint_kgm2: 30000, measured_kgm2: 30001.829734131225}  # J_a deviation +0.006 %
