# SPDX-License-Identifier: Apache-2.0
# Electrical-inertia calibration table (tb-calib electrical; docs/calibration.md).
id: cal-b2b-sim-2
basic_inertia_kgm2: 523.65708099999995
points:
  - {setpoint_kgm2: 1000, measured_kgm2: 1000.0307197394061}  # J_a deviation +0.006 %
  - {setpoint_kgm2: 1200, measured_kgm2: 1200.0698960326754}  # J_a deviation +0.010 %
  - {setpoint_kgm2: 1500, measured_kgm2: 1500.1025112170919}  # J_a deviation +0.010 %
  - {setpoint_kgm2: 2000, measured_kgm2: 2000.0071957548505}  # J_a deviation +0.000 %
  - {setpoint_kgm2: 3000, measured_kgm2: 3000.0462264688927}  # J_a deviation +0.002 %
  - {setpoint_kgm2: 5000, measured_kgm2: 5000.2929624408298}  # J_a deviation +0.007 %
  - {setpoint_kgm2: 10000, measured_kgm2: 10000.35492948484}  # J_a deviation +0.004 %
  - {setpoint_kgm2: 20000, measured_kgm2: 20001.006921264106}  # J_a deviation +0.005 %
  - {setpoint_kgm2: 30000, measured_kgm2: 30001.796680114167}  # J_a deviation +0.006 %
