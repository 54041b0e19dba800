# SPDX-License-Identifier: Apache-2.0
# tb_can: CAN transport over SocketCAN or the udpbus userspace loopback bus; tests; benchmark.
tb_add_library(tb_can SOURCES src/can.c src/socketcan.c src/udpbus.c DEPS tb_error)

tb_add_test(test_can SOURCES tests/test_can.c DEPS tb_can LABELS unit TIMEOUT 60)
target_include_directories(test_can PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)

# Latency benchmark: figures printed, no pass/fail on speed (label bench).
add_executable(bench_can bench/bench_can.c)
set_target_properties(bench_can PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
target_link_libraries(bench_can PRIVATE tb_can tb_warnings tb_sanitizers m)
add_test(NAME bench_can COMMAND bench_can)
set_tests_properties(bench_can PROPERTIES TIMEOUT 120 LABELS bench)
