# SPDX-License-Identifier: Apache-2.0
# Electrical-inertia calibration table (tb-calib electrical; docs/calibration.md).
id: cal-b2b-sim-1
basic_inertia_kgm2: 523.13999999999999
points:
  - {setpoint_kgm2: 1200, measured_kgm2: 1200.2708162570204}  # J_a deviation +0.040 %
  - {setpoint_kgm2: 1500, measured_kgm2: 1497.6943261878378}  # J_a deviation -0.236 %
  - {setpoint_kgm2: 2000, measured_kgm2: 1998.6683139359418}  # J_a deviation -0.090 %
  - {setpoint_kgm2: 3000, measured_kgm2: 2999.3753919952987}  # J_a deviation -0.025 %
  - {setpoint_kgm2: 5000, measured_kgm2: 4999.5728554566713}  # J_a deviation -0.010 %
  - {setpoint_kgm2: 10000, measured_kgm2: 9998.5742265987192}  # J_a deviation -0.015 %
  - {setpoint_kgm2: 20000, measured_kgm2: 19995.111734435501}  # J_a deviation -0.025 %
  - {setpoint_kgm2: 30000, measured_kgm2: 29990.050052735864}  # J_a deviation -0.034 %
