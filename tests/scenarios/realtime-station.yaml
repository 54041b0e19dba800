# SPDX-License-Identifier: Apache-2.0
# The station file of the real-time load test (ctest scenario_paper-5.2-load-test_realtime):
# deploy/stations/station.yaml's values, but with room for the stalls of a shared 2-core VM.
# Its benchsim, two stations, recorder and master share the two cores; a 10..20 ms stall of
# the VM is 10..20 missed periods and, with the default 10 within 1 s, a controlled stop
# (seen about once in three runs). 64 within 1 s still stops a station that is really
# starved; a real bench keeps the default. The missed periods are also fewer samples than
# duration x rate (141 of 41 000 once, 0.3 %): the test gives tb-report
# --max-rate-error-pct=2 for that (default 0.1 %); continuity (no sequence gap) is still exact.
limits:
  overrun_stop_count: 64
  overrun_window_s: 1.0
