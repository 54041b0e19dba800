# SPDX-License-Identifier: Apache-2.0
# tb-benchsim tests: the core in one process (unit), the service with a CANopen test master
# as separate processes on the udpbus (integration).
tb_add_test(test_bsim SOURCES test_bsim.c DEPS tb_bsim tb_plant LABELS unit TIMEOUT 60)

# The test master: tb_co_master over tb_can, one station's side of the bus.
add_executable(tb-bsim-master co_master.c)
set_target_properties(tb-bsim-master PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_link_libraries(tb-bsim-master PRIVATE tb_canopen tb_can tb_rt tb_warnings tb_sanitizers m)

# Integration: the service and test masters as processes on the udpbus, one case each.
foreach(case startup determinism silent-node frame-drop frame-delay stuck-sensor torque-spike
        drive-fault bus-off bad-input dds-truth)
  add_test(NAME benchsim_${case}
    COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_benchsim.py ${CMAKE_BINARY_DIR}/bin
            ${CMAKE_BINARY_DIR}/tests ${PROJECT_SOURCE_DIR} ${case})
  set_tests_properties(benchsim_${case} PROPERTIES TIMEOUT 120 LABELS integration)
endforeach()
# Real time on wall-clock SYNC, judged against the machine's bare loop (rt_baseline, run
# beside it by tests/lib/rtqual.py); exit 77 (skipped) where the machine does not hold 1 kHz.
add_test(NAME benchsim_realtime
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_benchsim.py ${CMAKE_BINARY_DIR}/bin
          ${CMAKE_BINARY_DIR}/tests ${PROJECT_SOURCE_DIR} realtime)
set_tests_properties(benchsim_realtime PROPERTIES TIMEOUT 60 LABELS realtime RUN_SERIAL TRUE
                     SKIP_RETURN_CODE 77)

# Benchmark: 60 s of the vehicle bench in lock-step, printed as a figure.
add_test(NAME bench_benchsim
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_benchsim.py ${CMAKE_BINARY_DIR}/bin
          ${CMAKE_BINARY_DIR}/tests ${PROJECT_SOURCE_DIR} speed)
set_tests_properties(bench_benchsim PROPERTIES TIMEOUT 300 LABELS bench)

# With the lead's tb-station in the build: both stations as the masters, end to end.
if(TARGET tb-station)
  add_test(NAME benchsim_station
    COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_benchsim.py ${CMAKE_BINARY_DIR}/bin
            ${CMAKE_BINARY_DIR}/tests ${PROJECT_SOURCE_DIR} station)
  set_tests_properties(benchsim_station PROPERTIES TIMEOUT 120 LABELS integration)
endif()
