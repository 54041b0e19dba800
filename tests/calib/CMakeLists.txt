# SPDX-License-Identifier: Apache-2.0
# tb-calib end to end on the simulated rigs (integration; about 20 s on this machine).
if(TARGET tb-calib AND TARGET tb-master AND TARGET tb-recorder)
  add_test(NAME calib_end_to_end
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_calib.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(calib_end_to_end PROPERTIES TIMEOUT 180 LABELS "integration")
endif()
# The electrical calibration as a scenario over CAN and DDS (lock-step, about 15 s).
if(TARGET tb-calib AND TARGET tb-master AND TARGET tb-station AND TARGET tb-benchsim)
  add_test(NAME calib_scenario_electrical
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_calib_scenario.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}
            ${CMAKE_BINARY_DIR}/scenario-runs/calib-electrical-2227)
  set_tests_properties(calib_scenario_electrical PROPERTIES TIMEOUT 600 LABELS "integration")
endif()
