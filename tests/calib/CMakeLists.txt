# SPDX-License-Identifier: Apache-2.0
# tb-calib end to end on the simulated rigs (integration; about 20 s on this machine).
if(TARGET tb-calib AND TARGET tb-master)
  add_test(NAME calib_end_to_end
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_calib.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(calib_end_to_end PROPERTIES TIMEOUT 180 LABELS "integration")
endif()
