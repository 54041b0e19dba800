# SPDX-License-Identifier: Apache-2.0
# The record is part of the run (tests/recorder/test_record.py): both stations in torque
# mode on flywheel rigs of their own for up to 30 s of station time, long enough for a
# stopped recorder to fall behind the stations' short test history (--sample-history-batches).
name: record-test
vehicle: ../../deploy/vehicles/tracked-30t.yaml
bench: ../../deploy/benches/flywheel.yaml
control_rate_hz: 1000
profiles:
  flat: {segments: [{length_m: 1000, grade_deg: 0}]}
steps:
  - {kind: configure, timeout_s: 40}
  - {kind: wait_ready, timeout_s: 20}
  - kind: run
    name: long
    mode: torque
    torque_setpoint_nm: 500
    duration_s: 30
    timeout_s: 240  # wall clock: lock-step on a loaded machine may be slower than real time
    criteria: {min_sample_fraction: 0, stopped_within_s: 120}
  - {kind: stop}
