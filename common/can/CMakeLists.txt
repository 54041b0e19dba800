# SPDX-License-Identifier: Apache-2.0
# tb_can: CAN transport over SocketCAN or the udpbus userspace loopback bus; tests; benchmark.
tb_add_library(tb_can SOURCES src/can.c src/socketcan.c src/udpbus.c src/can_log.c DEPS tb_error)

tb_add_test(test_can SOURCES tests/test_can.c DEPS tb_can LABELS unit TIMEOUT 60)
target_include_directories(test_can PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# can-utils' log format (tb-canlog), byte for byte.
tb_add_test(test_can_log SOURCES tests/test_can_log.c DEPS tb_can LABELS unit TIMEOUT 30)

# Latency benchmark: figures printed, no pass/fail on speed (label bench).
add_executable(bench_can bench/bench_can.c)
set_target_properties(bench_can PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
target_link_libraries(bench_can PRIVATE tb_can tb_warnings tb_sanitizers m)
add_test(NAME bench_can COMMAND bench_can)
set_tests_properties(bench_can PROPERTIES TIMEOUT 120 LABELS bench)

# Fuzzing the udpbus datagram decoder with libFuzzer (clang only; the project builds with
# gcc): built by a custom command from the library sources, run by ctest for a bounded time.
find_program(TB_CLANG NAMES clang clang-14)
if(TB_CLANG)
  set(can_fuzz_bin ${CMAKE_BINARY_DIR}/tests/fuzz_udpbus)
  set(can_fuzz_srcs
    ${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz_udpbus.c ${CMAKE_CURRENT_SOURCE_DIR}/src/can.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/udpbus.c ${CMAKE_CURRENT_SOURCE_DIR}/src/socketcan.c
    ${PROJECT_SOURCE_DIR}/common/error/src/error.c)
  add_custom_command(OUTPUT ${can_fuzz_bin}
    COMMAND ${TB_CLANG} -std=c11 -D_GNU_SOURCE -g -O1 -Wall -Wextra
      -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
      -I${CMAKE_CURRENT_SOURCE_DIR}/include -I${CMAKE_CURRENT_SOURCE_DIR}/src
      -I${PROJECT_SOURCE_DIR}/common/error/include
      ${can_fuzz_srcs} -o ${can_fuzz_bin}
    DEPENDS ${can_fuzz_srcs} ${CMAKE_CURRENT_SOURCE_DIR}/include/tb/can.h
      ${CMAKE_CURRENT_SOURCE_DIR}/src/can_priv.h
    COMMENT "Building libFuzzer target fuzz_udpbus with ${TB_CLANG}"
    VERBATIM)
  add_custom_target(fuzz_udpbus_build ALL DEPENDS ${can_fuzz_bin})
  set(can_fuzz_work ${CMAKE_BINARY_DIR}/fuzz/udpbus)
  # 20 s of fuzzing (label fuzz); the corpus grows in the build folder.
  add_test(NAME fuzz_udpbus
    COMMAND sh -c "mkdir -p '${can_fuzz_work}' && exec '${can_fuzz_bin}' -max_total_time=20 -timeout=5 -print_final_stats=1 '${can_fuzz_work}'")
  set_tests_properties(fuzz_udpbus PROPERTIES TIMEOUT 120 LABELS fuzz)
  # A short run in the unit label.
  add_test(NAME fuzz_udpbus_smoke COMMAND ${can_fuzz_bin} -runs=20000 -timeout=5 -seed=1)
  set_tests_properties(fuzz_udpbus_smoke PROPERTIES TIMEOUT 60 LABELS unit)
endif()
