# SPDX-License-Identifier: Apache-2.0
# The paper's scenarios end to end (simulator, both stations, recorder, master, report):
# every one in lock-step, and the load test once in real time (30 s). Each run passes only
# when the master's criteria and the report's paper-style checks both pass; each starts
# from an empty results folder (scenario_test.sh).
set(scenario_test ${CMAKE_CURRENT_SOURCE_DIR}/scenario_test.sh)
foreach(scn paper-5.2-load-test paper-5.2-gear-shift paper-5.3-slope paper-5.4-acceleration)
  add_test(NAME scenario_${scn}
    COMMAND ${scenario_test} ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}
            ${CMAKE_BINARY_DIR}/scenario-runs/${scn}
            ${PROJECT_SOURCE_DIR}/deploy/scenarios/${scn}.yaml)
  set_tests_properties(scenario_${scn} PROPERTIES LABELS integration TIMEOUT 900)
endforeach()
# Real time: the load-simulation deviation within the project's 0.2 % (the scenario's 1 % is
# the paper's). Measured on this loaded 2-core VM: 0.00-0.02 % per side and for the vehicle
# (docs/scenarios.md); the margin is for the meter noise and the tracking at the window's ends.
# Label realtime: the machine is qualified by the bare loop before and beside the run (exit
# 77, skipped, where it does not hold 1 kHz), and the stations' overruns and the sample count
# are judged against the loop's overruns (scenario_test.sh --realtime, tests/lib/rtqual.py).
add_test(NAME scenario_paper-5.2-load-test_realtime
  COMMAND ${scenario_test} ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}
          ${CMAKE_BINARY_DIR}/scenario-runs/paper-5.2-load-test-realtime
          ${PROJECT_SOURCE_DIR}/deploy/scenarios/paper-5.2-load-test.yaml
          --max-load-error-pct 0.2 --realtime scenario_paper-5.2-load-test_realtime
          --clock realtime --station ${CMAKE_CURRENT_SOURCE_DIR}/realtime-station.yaml)
set_tests_properties(scenario_paper-5.2-load-test_realtime PROPERTIES LABELS realtime TIMEOUT 600
                     RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
