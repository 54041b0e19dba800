# SPDX-License-Identifier: Apache-2.0
# The robustness matrix (issue 14): the true bench differs from what the station file
# assumes, the station is not told. Each case is a set of bench-file station keys
# (docs/plant.md), put on both stations of each scenario's own bench file: the variant is
# that bench file with `left:` and `right:` overrides beside its `stations: both:` block
# (tb_robust --write-benches DIR writes them, for ./scripts/run-bench). One station file
# (tb_robust --station) must hold across every case with no per-case tuning, with the
# goals below. Factors are against the scenario benches (deploy/benches/scenario-*.yaml:
# the eq. 39-40 station, warm at 40 °C and drifting, 2^20-count encoder, 10 N·m meter noise).
goals:
  skip_s: 1.0              # the first second of a run is not judged (start transient)
  speed_rms_pct: 0.3       # RMS(ω_em − true sprocket speed) over the mean true speed
  limit_share_pct: 0.1     # command at ±limits.command_torque_nm, share of cycles
  chatter_nm: 500          # RMS(command − its 20 Hz low-pass), sprocket side
# Short lock-step variants of the paper scenarios: their vehicle, profile and bench file,
# the first duration_s of the run (in-process: tb_robust, docs/testing.md).
scenarios:
  - {name: load-test, file: ../../deploy/scenarios/paper-5.2-load-test.yaml, duration_s: 12}
  - {name: gear-shift, file: ../../deploy/scenarios/paper-5.2-gear-shift.yaml, duration_s: 22}
  - {name: slope, file: ../../deploy/scenarios/paper-5.3-slope.yaml, duration_s: 24}
cases:
  - {name: nominal, station: "{}",
     expect_fail: "station.yaml of 42956d3: worst speed RMS 1.76 %, at limit 0.74 %, chatter 9016 N·m"}
  - {name: motor-gain-0.7, station: "{motor: {gain: 0.7}}",
     expect_fail: "station.yaml of 42956d3: worst speed RMS 1.48 %, at limit 0.52 %, chatter 8921 N·m"}
  - {name: motor-gain-1.3, station: "{motor: {gain: 1.3}}",
     expect_fail: "station.yaml of 42956d3: worst speed RMS 2.45 %, at limit 2.07 %, chatter 9612 N·m"}
  # Time constants x0.7 / x1.3: a2 by the factor squared, a1 by the factor (same damping).
  - {name: drive-lag-0.7, station: "{motor: {a2_s2: 0.00036407, a1_s: 0.005082}}",
     expect_fail: "station.yaml of 42956d3: worst speed RMS 18.32 %, at limit 99.82 %, chatter 16594 N·m; alarm tracking error"}
  - {name: drive-lag-1.3, station: "{motor: {a2_s2: 0.00125567, a1_s: 0.009438}}",
     expect_fail: "station.yaml of 42956d3: worst speed RMS 22.37 %, at limit 0.54 %, chatter 8843 N·m"}
  - {name: inertia-0.7, station: "{bench: {inertia_kgm2: 354.9}}",
     expect_fail: "station.yaml of 42956d3: worst speed RMS 6.63 %, at limit 54.83 %, chatter 13754 N·m; alarm tracking error"}
  - {name: inertia-1.3, station: "{bench: {inertia_kgm2: 659.1}}",
     expect_fail: "station.yaml of 42956d3: worst speed RMS 2.02 %, at limit 0.22 %, chatter 8837 N·m"}
  # Viscous x0.4 and x2 of eq. 40's 24 N·m·s/rad, each with a Coulomb term (none nominal).
  - {name: friction-0.4, station: "{bench: {friction: {viscous_nms_rad: 9.6, coulomb_nm: 100}}}",
     expect_fail: "station.yaml of 42956d3: worst speed RMS 2.41 %, at limit 0.75 %, chatter 9044 N·m"}
  - {name: friction-2, station: "{bench: {friction: {viscous_nms_rad: 48, coulomb_nm: 400}}}",
     expect_fail: "station.yaml of 42956d3: worst speed RMS 2.42 %, at limit 0.75 %, chatter 9390 N·m"}
  # A hot bench: 100 °C from the start, motor gain 1.16, friction at its 0.4 clamp.
  - {name: thermal-hot, station: "{thermal: {initial_c: 100}}",
     expect_fail: "station.yaml of 42956d3: worst speed RMS 2.66 %, at limit 1.01 %, chatter 9094 N·m"}
  # The cardan shaft that deploy/benches/vehicle.yaml suggests, and +-30 % of it (the soft
  # end also the loosest: stiffness and damping x0.7, backlash x1.3; the stiff end reverse).
  - {name: shaft, station: "{shaft: {stiffness_nm_rad: 2.0e6, damping_nms_rad: 500, backlash_rad: 0.002}}",
     expect_fail: "station.yaml of 42956d3: worst speed RMS 1.35 %, at limit 2.29 %, chatter 3035 N·m; alarm implausible sensor (stopped)"}
  - {name: shaft-soft, station: "{shaft: {stiffness_nm_rad: 1.4e6, damping_nms_rad: 350, backlash_rad: 0.0026}}",
     expect_fail: "station.yaml of 42956d3: worst speed RMS 0.30 %, at limit 1.30 %, chatter 2229 N·m; alarm implausible sensor (stopped)"}
  - {name: shaft-stiff, station: "{shaft: {stiffness_nm_rad: 2.6e6, damping_nms_rad: 650, backlash_rad: 0.0014}}",
     expect_fail: "station.yaml of 42956d3: worst speed RMS 0.36 %, at limit 1.54 %, chatter 3030 N·m; alarm implausible sensor (stopped)"}
  - {name: encoder-16bit, station: "{encoder: {counts_per_rev: 65536}}",
     expect_fail: "station.yaml of 42956d3: worst speed RMS 65.52 %, at limit 73.66 %, chatter 34987 N·m"}
  - {name: encoder-noise, station: "{encoder: {noise_sd_rad: 1.0e-4}}",
     expect_fail: "station.yaml of 42956d3: worst speed RMS 2.14 %, at limit 0.00 %, chatter 0 N·m; alarm implausible sensor (stopped)"}
  - {name: meter-noise-1.3, station: "{torque_meter: {noise_sd_nm: 13}}",
     expect_fail: "station.yaml of 42956d3: worst speed RMS 1.52 %, at limit 0.78 %, chatter 9006 N·m"}
  - {name: meter-gain-1pct, station: "{torque_meter: {gain_error: 0.01}}",
     expect_fail: "station.yaml of 42956d3: worst speed RMS 2.31 %, at limit 0.77 %, chatter 9032 N·m"}
  # Every worst end at once (each chosen from the margins table of docs/control.md).
  - name: all-worst
    expect_fail: "station.yaml of 42956d3: worst speed RMS 2.12 %, at limit 0.00 %, chatter 0 N·m; alarm implausible sensor (stopped)"
    station: >-
      {motor: {gain: 1.3, a2_s2: 0.00125567, a1_s: 0.009438},
       bench: {inertia_kgm2: 354.9, friction: {viscous_nms_rad: 9.6, coulomb_nm: 100}},
       shaft: {stiffness_nm_rad: 1.4e6, damping_nms_rad: 350, backlash_rad: 0.0026},
       encoder: {counts_per_rev: 65536, noise_sd_rad: 1.0e-4},
       torque_meter: {noise_sd_nm: 13, gain_error: 0.01}}
