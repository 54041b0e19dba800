# SPDX-License-Identifier: Apache-2.0
# The robustness matrix (issue 14): the true bench differs from what the station file
# assumes, the station is not told. Each case is a set of bench-file station keys
# (docs/plant.md), put on both stations of each scenario's own bench file: the variant is
# that bench file with `left:` and `right:` overrides beside its `stations: both:` block
# (tb_robust --write-benches DIR writes them, for ./scripts/run-bench). One station file
# (tb_robust --station; ctest uses deploy/stations/robust.yaml) must hold across every case
# with no per-case tuning, with the goals below. Where it does not yet, a case says so:
# known: the figures it reaches (a run worse than them fails: a regression guard, the goals
# are still printed), or expect_fail: why it cannot run (not judged). Factors are against the scenario benches (deploy/benches/scenario-*.yaml:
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
     known: {speed_rms_pct: 0.55, chatter_nm: 600,
             why: "robust.yaml, measured: speed RMS 0.483 %, at limit 0.00 %, chatter 536 N·m"}}
  - {name: motor-gain-0.7, station: "{motor: {gain: 0.7}}",
     known: {speed_rms_pct: 0.65, chatter_nm: 600,
             why: "robust.yaml, measured: speed RMS 0.581 %, at limit 0.00 %, chatter 538 N·m"}}
  - {name: motor-gain-1.3, station: "{motor: {gain: 1.3}}",
     known: {speed_rms_pct: 0.50, chatter_nm: 600,
             why: "robust.yaml, measured: speed RMS 0.433 %, at limit 0.00 %, chatter 538 N·m"}}
  # Time constants x0.7 / x1.3: a2 by the factor squared, a1 by the factor (same damping).
  - {name: drive-lag-0.7, station: "{motor: {a2_s2: 0.00036407, a1_s: 0.005082}}",
     known: {speed_rms_pct: 0.55, chatter_nm: 650,
             why: "robust.yaml, measured: speed RMS 0.488 %, at limit 0.00 %, chatter 568 N·m"}}
  - {name: drive-lag-1.3, station: "{motor: {a2_s2: 0.00125567, a1_s: 0.009438}}",
     known: {speed_rms_pct: 0.55, chatter_nm: 600,
             why: "robust.yaml, measured: speed RMS 0.481 %, at limit 0.00 %, chatter 529 N·m"}}
  - {name: inertia-0.7, station: "{bench: {inertia_kgm2: 354.9}}",
     known: {speed_rms_pct: 0.60, chatter_nm: 950,
             why: "robust.yaml, measured: speed RMS 0.505 %, at limit 0.00 %, chatter 834 N·m"}}
  - {name: inertia-1.3, station: "{bench: {inertia_kgm2: 659.1}}",
     known: {speed_rms_pct: 0.55, chatter_nm: 700,
             why: "robust.yaml, measured: speed RMS 0.460 %, at limit 0.00 %, chatter 630 N·m"}}
  # Viscous x0.4 and x2 of eq. 40's 24 N·m·s/rad, each with a Coulomb term (none nominal).
  - {name: friction-0.4, station: "{bench: {friction: {viscous_nms_rad: 9.6, coulomb_nm: 100}}}",
     known: {speed_rms_pct: 0.55, chatter_nm: 600,
             why: "robust.yaml, measured: speed RMS 0.484 %, at limit 0.00 %, chatter 540 N·m"}}
  - {name: friction-2, station: "{bench: {friction: {viscous_nms_rad: 48, coulomb_nm: 400}}}",
     known: {speed_rms_pct: 0.55, chatter_nm: 600,
             why: "robust.yaml, measured: speed RMS 0.485 %, at limit 0.00 %, chatter 539 N·m"}}
  # A hot bench: 100 °C from the start, motor gain 1.16, friction at its 0.4 clamp.
  - {name: thermal-hot, station: "{thermal: {initial_c: 100}}",
     known: {speed_rms_pct: 0.55, chatter_nm: 600,
             why: "robust.yaml, measured: speed RMS 0.461 %, at limit 0.00 %, chatter 534 N·m"}}
  # The cardan shaft that deploy/benches/vehicle.yaml suggests, and +-30 % of it (the soft
  # end also the loosest: stiffness and damping x0.7, backlash x1.3; the stiff end reverse).
  - {name: shaft, station: "{shaft: {stiffness_nm_rad: 2.0e6, damping_nms_rad: 500, backlash_rad: 0.002}}",
     expect_fail: "robust.yaml: the shaft mode goes unstable, overtorque stop in every scenario"}
  - {name: shaft-soft, station: "{shaft: {stiffness_nm_rad: 1.4e6, damping_nms_rad: 350, backlash_rad: 0.0026}}",
     expect_fail: "robust.yaml: the shaft mode goes unstable, overtorque stop in every scenario"}
  - {name: shaft-stiff, station: "{shaft: {stiffness_nm_rad: 2.6e6, damping_nms_rad: 650, backlash_rad: 0.0014}}",
     expect_fail: "robust.yaml: the shaft mode goes unstable, overtorque stop in every scenario"}
  - {name: encoder-16bit, station: "{encoder: {counts_per_rev: 65536}}",
     known: {speed_rms_pct: 0.55, chatter_nm: 8150,
             why: "robust.yaml, measured: speed RMS 0.497 %, at limit 0.00 %, chatter 7394 N·m"}}
  - {name: encoder-noise, station: "{encoder: {noise_sd_rad: 1.0e-4}}",
     known: {speed_rms_pct: 3.60, limit_share_pct: 1.6, chatter_nm: 16900,
             why: "robust.yaml, measured: speed RMS 3.236 %, at limit 1.37 %, chatter 15344 N·m"}}
  - {name: meter-noise-1.3, station: "{torque_meter: {noise_sd_nm: 13}}",
     known: {speed_rms_pct: 0.55, chatter_nm: 600,
             why: "robust.yaml, measured: speed RMS 0.483 %, at limit 0.00 %, chatter 534 N·m"}}
  - {name: meter-gain-1pct, station: "{torque_meter: {gain_error: 0.01}}",
     known: {speed_rms_pct: 0.55, chatter_nm: 550,
             why: "robust.yaml, measured: speed RMS 0.483 %, at limit 0.00 %, chatter 502 N·m (496 before the bench's sprocket became the vehicle file's 8.9 kg·m², was 15)"}}
  # Every worst end at once (each chosen from the margins table of docs/control.md).
  - name: all-worst
    expect_fail: "robust.yaml: the shaft mode goes unstable, overtorque stop in every scenario"
    station: >-
      {motor: {gain: 1.3, a2_s2: 0.00125567, a1_s: 0.009438},
       bench: {inertia_kgm2: 354.9, friction: {viscous_nms_rad: 9.6, coulomb_nm: 100}},
       shaft: {stiffness_nm_rad: 1.4e6, damping_nms_rad: 350, backlash_rad: 0.0026},
       encoder: {counts_per_rev: 65536, noise_sd_rad: 1.0e-4},
       torque_meter: {noise_sd_nm: 13, gain_error: 0.01}}
