# SPDX-License-Identifier: Apache-2.0
# The paper's scenarios end to end (simulator, both stations, recorder, master, report):
# every one in lock-step, and the load test once in real time (30 s). Each run passes only
# when the master's criteria and the report's paper-style checks both pass.
set(run_scenario ${PROJECT_SOURCE_DIR}/scripts/run-scenario)
foreach(scn paper-5.2-load-test paper-5.2-gear-shift paper-5.3-slope paper-5.4-acceleration)
  add_test(NAME scenario_${scn}
    COMMAND ${run_scenario} ${PROJECT_SOURCE_DIR}/deploy/scenarios/${scn}.yaml
            --build ${CMAKE_BINARY_DIR} --out ${CMAKE_BINARY_DIR}/scenario-runs/${scn} --quiet)
  set_tests_properties(scenario_${scn} PROPERTIES LABELS integration TIMEOUT 900)
endforeach()
add_test(NAME scenario_paper-5.2-load-test_realtime
  COMMAND ${run_scenario} ${PROJECT_SOURCE_DIR}/deploy/scenarios/paper-5.2-load-test.yaml
          --clock realtime --build ${CMAKE_BINARY_DIR}
          --out ${CMAKE_BINARY_DIR}/scenario-runs/paper-5.2-load-test-realtime --quiet)
set_tests_properties(scenario_paper-5.2-load-test_realtime PROPERTIES LABELS integration TIMEOUT 600)
