# SPDX-License-Identifier: Apache-2.0
# Recorder integration tests: a stand-in station and the catch-up-after-kill-9 test.
add_executable(fake_station fake_station.c)
set_target_properties(fake_station PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_link_libraries(fake_station PRIVATE tb_topics tb_warnings tb_sanitizers)
add_test(NAME recorder_catchup_after_kill
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_recorder_catchup.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
set_tests_properties(recorder_catchup_after_kill PROPERTIES LABELS integration TIMEOUT 120)
# The record is part of the run (issue 15): a stopped recorder, a full disk, no recorder at
# all, each against the real programs in lock-step (tests/station's helpers).
if(TARGET tb-station AND TARGET tb-benchsim AND TARGET tb-master AND TARGET tbctl)
  foreach(case sigstop disk-full no-recorder)
    add_test(NAME recorder_record_${case}
      COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_record.py ${CMAKE_BINARY_DIR}/bin
              ${PROJECT_SOURCE_DIR} ${case})
    set_tests_properties(recorder_record_${case} PROPERTIES LABELS integration TIMEOUT 300
                         SKIP_RETURN_CODE 77)
  endforeach()
endif()
