# SPDX-License-Identifier: Apache-2.0
# Lock-step determinism: the same scenario idle and beside busy loops gives the same samples.
if(TARGET tb-station AND TARGET tb-benchsim AND TARGET tb-master AND TARGET tb-recorder)
  add_test(NAME lockstep_same_samples_under_load
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_same_samples.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}
            ${CMAKE_BINARY_DIR}/lockstep-runs deploy/scenarios/paper-5.2-load-test.yaml 2)
  set_tests_properties(lockstep_same_samples_under_load PROPERTIES LABELS integration
                       TIMEOUT 600 RUN_SERIAL TRUE)
endif()
