# SPDX-License-Identifier: Apache-2.0
# Electrical-inertia calibration table (tb-calib electrical; docs/calibration.md).
id: cal-b2b-sim-4
basic_inertia_kgm2: 523.18876720000003
points:
  - {setpoint_kgm2: 1000, measured_kgm2: 999.97137165111053}  # J_a deviation -0.006 %
  - {setpoint_kgm2: 1200, measured_kgm2: 1200.0289936579738}  # J_a deviation +0.004 %
  - {setpoint_kgm2: 1500, measured_kgm2: 1500.0166126507861}  # J_a deviation +0.002 %
  - {setpoint_kgm2: 2000, measured_kgm2: 1999.9812611721354}  # J_a deviation -0.001 %
  - {setpoint_kgm2: 3000, measured_kgm2: 2999.9972319621847}  # J_a deviation -0.000 %
  - {setpoint_kgm2: 5000, measured_kgm2: 5000.1113464594409}  # J_a deviation +0.002 %
  - {setpoint_kgm2: 10000, measured_kgm2: 10000.206327798769}  # J_a deviation +0.002 %
  - {setpoint_kgm2: 20000, measured_kgm2: 20000.819489225261}  # J_a deviation +0.004 %
  - {setpoint_kgm2: 30000, measured_kgm2: 30001.508351510471}  # J_a deviation +0.005 %
