# SPDX-License-Identifier: Apache-2.0
# tb-master and tbctl integration tests against stand-in stations on loopback DDS.
add_executable(standin_station standin_station.c)
set_target_properties(standin_station PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_link_libraries(standin_station PRIVATE tb_topics tb_wire tb_warnings tb_sanitizers m)
add_test(NAME master_scenarios
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_master.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
          ${CMAKE_BINARY_DIR}/tests/standin_station)
set_tests_properties(master_scenarios PROPERTIES LABELS integration TIMEOUT 180)

# End to end on the real station and bench simulator, when they are part of the build.
if(TARGET tb-station AND TARGET tb-benchsim AND TARGET tb-master)
  add_test(NAME master_on_benchsim
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_master_bench.sh ${CMAKE_BINARY_DIR}/bin
            ${PROJECT_SOURCE_DIR})
  set_tests_properties(master_on_benchsim PROPERTIES LABELS integration TIMEOUT 180)
endif()

# One master at a time: a second master refuses, naming the holder.
add_test(NAME master_one_at_a_time
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_two_masters.sh ${CMAKE_BINARY_DIR}/bin
          ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/tests/standin_station)
set_tests_properties(master_one_at_a_time PROPERTIES LABELS integration TIMEOUT 120)
