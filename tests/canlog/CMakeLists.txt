# SPDX-License-Identifier: Apache-2.0
# tb-canlog: what it writes from the udpbus is read by can-utils (log2asc) frame for frame,
# and a station with the bench simulator shows its node ids on the bus.
add_executable(send_frames send_frames.c)
set_target_properties(send_frames PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_link_libraries(send_frames PRIVATE tb_can tb_warnings tb_sanitizers)
add_test(NAME canlog_can_utils
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_canlog.sh ${CMAKE_BINARY_DIR}/bin
          $<TARGET_FILE:send_frames> ${PROJECT_SOURCE_DIR})
set_tests_properties(canlog_can_utils PROPERTIES LABELS integration TIMEOUT 90 SKIP_RETURN_CODE 77)
