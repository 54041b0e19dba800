# SPDX-License-Identifier: Apache-2.0
# A load station on a fast drive (deploy/benches/calib-back-to-back-fast.yaml: 250 Hz,
# damping 0.7, CHOSEN, not the paper's eq. 39). Everything else as station.yaml. The drive's
# lag must be the real one: the compensation cancels it and the DOB models what is left
# (docs/control.md); with the eq. 39 values on this drive the inertia loop is unstable.
control:
  drive_lag: {a2_s2: 4.053e-7, a1_s: 8.913e-4}
  drive_comp_tau_s: 0.001
  torque_ff_lead_s: 0.008
  torque_ff_lead_pole_s: 0.002
  dob_q_tau_s: 0.005          # 3 ms (station.yaml) is unstable with this drive's faster lag
