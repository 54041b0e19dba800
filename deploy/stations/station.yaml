# SPDX-License-Identifier: Apache-2.0
# A load station (one per drive sprocket; the side is given with --side). Every key is
# optional; these are the defaults. tb-station --help lists the command-line overrides.
control_rate_hz: 1000        # 100..5000; refused above 60 % CAN bus load (docs/can.md)
clock: realtime              # realtime | lockstep (tests, with tb-benchsim --clock lockstep)
can:
  left: udpbus:tb-left       # socketcan:can0 on a real bench
  right: udpbus:tb-right
  bitrate_bps: 1000000
nodes: {master: 1, drive: 5, sensor: 6}
heartbeat_ms: {master: 50, drive: 50, sensor: 50, timeout: 200}
drive:
  rated_torque_nm: 5000      # 0x6076, motor side: one per mille is 5 N·m
  gear_ratio: 1.0            # motor : sprocket (the simulated bench has no reducer)
rated_speed_rad_s: 60        # sprocket side; overspeed warns above, stops at 1.1x, trips at 1.2x
physical_inertia_kgm2: 8.9   # vehicle inertia physically on this shaft: its sprocket (docs/plant.md)
control:
  dob_q_tau_s: 0.003         # disturbance-observer filter time constant (docs/control.md)
  kp: 8000                   # PI on the speed error, N·m per rad/s
  ki: 30000                  # N·m per rad
  nominal_inertia_kgm2: 1000 # DOB nominal inertia: the bench's 507 plus a typical share of
                             # the vehicle's drivetrain that turns with the shaft (engine and
                             # gearbox through the gear: 50..1200 kg·m² from sixth to first)
  rate_limit_nm_s: 1.0e7     # command slew limit (1e6 limit-cycles with the clutch spike)
  drive_lag: {a2_s2: 0.000743, a1_s: 0.00726}  # the drive's torque lag (paper eq. 39)
  drive_comp_tau_s: 0.003    # cancel that lag, put a critically damped 3 ms one in its
                             # place (0: off; at least half the control period)
  torque_ff: true            # feed the measured driving torque forward (the DOB then
                             # estimates only the rest)
  torque_ff_lead_s: 0.008    # inertia mode: a lead on it for the meter-to-torque delay,
  torque_ff_lead_pole_s: 0.002  # (1 + 8 ms s) / (1 + 2 ms s); 0: static
  road_torque_ff_lead_s: 0   # road-load mode: static (a lead there is unstable on a warm
                             # bench: the vehicle's drivetrain behind the meter, docs/control.md)
limits:
  command_torque_nm: 40000   # controller output, sprocket side (the motor's limit)
  torque_nm: 45000           # measured torque: controlled stop above, e-stop at 1.25x
  tracking_rad_s: 3.0        # tracking error: warn above half, stop after 0.5 s above
  overrun_stop_count: 10     # missed control periods (1..64) within overrun_window_s:
  overrun_window_s: 1.0      # controlled stop (one overrun warns)
  inertia_min_kgm2: 500      # inertia mode: set points taken (the calibrated 1000..30000
  inertia_max_kgm2: 40000    # with a margin); a start outside is refused, PARAM_REJECTED
realtime:
  lock_memory: true          # mlockall; a warning where not permitted
  priority: 80               # SCHED_FIFO of the control thread; 0 leaves it time-shared
  cpu: -1                    # pin the control thread to this CPU; -1 leaves it free
