# SPDX-License-Identifier: Apache-2.0
# Late start and restart cases of test_station.py: a configure that waits long enough for a
# station started after the parameters went out (durable topics), then a short torque run
# on the flywheel rigs (one tb-benchsim per station).
name: station-late
vehicle: ../../deploy/vehicles/tracked-30t.yaml
bench: ../../deploy/benches/flywheel.yaml
control_rate_hz: 1000
profiles:
  flat: {segments: [{length_m: 1000, grade_deg: 0}]}
steps:
  - {kind: configure, timeout_s: 40}
  - {kind: wait_ready, timeout_s: 20}
  - kind: run
    name: after
    mode: torque
    torque_setpoint_nm: 5000
    duration_s: 1
    timeout_s: 120  # wall clock (also stopped_within_s): lock-step under ASan on a loaded
                    # machine is slower than real time
    criteria: {min_sample_fraction: 0, stopped_within_s: 120}
  - {kind: stop}
