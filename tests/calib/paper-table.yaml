# SPDX-License-Identifier: Apache-2.0
# Test table for the paper's correction (§5.1, Table 1): around 2700 kg m^2 the bench
# simulates 2723.6 / 2703.05 = 0.76 % too much, so 2723.6 requested needs 2703.05 as input.
id: paper-fig24
basic_inertia_kgm2: 523.96
points:
  - {setpoint_kgm2: 2000, measured_kgm2: 2015.2046762}      # 2000 * 2723.6 / 2703.05
  - {setpoint_kgm2: 3500, measured_kgm2: 3526.6081833}      # 3500 * 2723.6 / 2703.05
