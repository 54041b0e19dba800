# SPDX-License-Identifier: Apache-2.0
# Whole-bench lock-step speed, idle and beside two busy loops (figures, label bench).
if(TARGET tb-station AND TARGET tb-benchsim AND TARGET tb-master AND TARGET bench_can)
  add_test(NAME bench_lockstep
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench_lockstep.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties(bench_lockstep PROPERTIES LABELS bench TIMEOUT 600 RUN_SERIAL TRUE)
endif()
