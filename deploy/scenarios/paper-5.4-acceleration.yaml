# SPDX-License-Identifier: Apache-2.0
# Acceleration tests of Lv et al. 2019 §5.4, Table 2: six runs of the 30 t vehicle on a
# flat road (f = 0.05), each accelerating through one speed band, maximum steady speeds
# from 9.8 to 58.85 km/h.
#
# From the paper (Table 2): minimum and maximum speed, acceleration time and average
# acceleration of each band.
# CHOSEN, NOT FROM THE PAPER: the 1 kHz rate, the run lengths (the band's time plus a
# run-in and a margin), the tolerances of 10 % on time and acceleration (the paper gives
# none; its rows agree with (v_max - v_min) / t to its printed 0.01 m/s^2). Which speed
# each run drives to is the bench driver's (the bench file); the band windows say where
# tb-report measures.
# stopped_within_s 40 (CHOSEN): the controlled stop ramps the model's speed at the station's
# stop_decel (2 rad/s^2), 29 s from band 6's 57 rad/s; counted in station time (lock-step
# pacing, docs/lockstep.md), so the default 15 s no longer passes by the wall clock's speed.
# Between runs the stations stop the vehicle and hold it in gear: the bench's driver
# declutches and the engine idles (docs/plant.md), so each run starts from idle.
name: paper-5.4-acceleration
description: 30 t vehicle, six acceleration runs over the speed bands of Table 2
vehicle: ../vehicles/tracked-30t.yaml
bench: ../benches/scenario-acceleration.yaml
control_rate_hz: 1000
profiles:
  flat-10km: {segments: [{length_m: 10000, grade_deg: 0}]}
steps:
  - {kind: configure, profile: flat-10km}
  - {kind: wait_ready, timeout_s: 10}
  - {kind: run, name: band-1, mode: road_load, duration_s: 20, criteria: {speed_error_skip_s: 1, stopped_within_s: 40}}
  - {kind: configure, profile: flat-10km}
  - {kind: wait_ready, timeout_s: 10}
  - {kind: run, name: band-2, mode: road_load, duration_s: 20, criteria: {speed_error_skip_s: 1, stopped_within_s: 40}}
  - {kind: configure, profile: flat-10km}
  - {kind: wait_ready, timeout_s: 10}
  - {kind: run, name: band-3, mode: road_load, duration_s: 25, criteria: {speed_error_skip_s: 1, stopped_within_s: 40}}
  - {kind: configure, profile: flat-10km}
  - {kind: wait_ready, timeout_s: 10}
  - {kind: run, name: band-4, mode: road_load, duration_s: 30, criteria: {speed_error_skip_s: 1, stopped_within_s: 40}}
  - {kind: configure, profile: flat-10km}
  - {kind: wait_ready, timeout_s: 10}
  - {kind: run, name: band-5, mode: road_load, duration_s: 40, criteria: {speed_error_skip_s: 1, stopped_within_s: 40}}
  - {kind: configure, profile: flat-10km}
  - {kind: wait_ready, timeout_s: 10}
  - {kind: run, name: band-6, mode: road_load, duration_s: 60, criteria: {speed_error_skip_s: 1, stopped_within_s: 40}}
  - {kind: stop}
report:
  analysis: acceleration_bands
  windows:
    - {name: band-1, run: band-1, min_speed_km_h: 3.32, max_speed_km_h: 9.08, expected_time_s: 5.15,
       expected_accel_m_s2: 0.31}
    - {name: band-2, run: band-2, min_speed_km_h: 4.65, max_speed_km_h: 13.52, expected_time_s: 5.93,
       expected_accel_m_s2: 0.41}
    - {name: band-3, run: band-3, min_speed_km_h: 5.85, max_speed_km_h: 20.21, expected_time_s: 6.84,
       expected_accel_m_s2: 0.58}
    - {name: band-4, run: band-4, min_speed_km_h: 7.10, max_speed_km_h: 28.92, expected_time_s: 9.00,
       expected_accel_m_s2: 0.67}
    - {name: band-5, run: band-5, min_speed_km_h: 7.84, max_speed_km_h: 40.99, expected_time_s: 15.26,
       expected_accel_m_s2: 0.61}
    - {name: band-6, run: band-6, min_speed_km_h: 5.46, max_speed_km_h: 58.85, expected_time_s: 34.85,
       expected_accel_m_s2: 0.43}
  thresholds:
    max_time_error_pct: 10
    max_accel_error_pct: 10
