# SPDX-License-Identifier: Apache-2.0
# tb_canopen: CANopen subset (CiA 301 + CiA 402) without I/O: codecs, master, drive and sensor nodes.
tb_add_library(tb_canopen
  SOURCES src/codec.c src/cia402.c src/slave.c src/drive.c src/sensor.c src/master.c
  DEPS tb_error
  PRIVATE_DEPS m)
tb_add_test(test_canopen_codec SOURCES tests/test_canopen_codec.c DEPS tb_canopen LABELS unit TIMEOUT 60)
tb_add_test(test_canopen_cia402 SOURCES tests/test_canopen_cia402.c DEPS tb_canopen LABELS unit TIMEOUT 60)
tb_add_test(test_canopen_system SOURCES tests/test_canopen_system.c DEPS tb_canopen LABELS unit TIMEOUT 60)
# deploy/canopen/*.eds against the object dictionary the devices serve over SDO.
tb_add_test(test_canopen_eds SOURCES tests/test_canopen_eds.c DEPS tb_canopen LABELS unit TIMEOUT 60)

# Fuzzing with libFuzzer (clang only; the project builds with gcc): the target is built by
# a custom command from the library sources, and run by ctest for a bounded time.
find_program(TB_CLANG NAMES clang clang-14)
if(TB_CLANG)
  set(fuzz_bin ${CMAKE_BINARY_DIR}/tests/fuzz_canopen)
  set(fuzz_srcs
    ${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz_canopen.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/codec.c ${CMAKE_CURRENT_SOURCE_DIR}/src/cia402.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/slave.c ${CMAKE_CURRENT_SOURCE_DIR}/src/drive.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/sensor.c ${CMAKE_CURRENT_SOURCE_DIR}/src/master.c
    ${PROJECT_SOURCE_DIR}/common/error/src/error.c)
  add_custom_command(OUTPUT ${fuzz_bin}
    COMMAND ${TB_CLANG} -std=c11 -D_GNU_SOURCE -g -O1 -Wall -Wextra
      -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
      -I${CMAKE_CURRENT_SOURCE_DIR}/include -I${CMAKE_CURRENT_SOURCE_DIR}/src
      -I${PROJECT_SOURCE_DIR}/common/error/include
      ${fuzz_srcs} -lm -o ${fuzz_bin}
    DEPENDS ${fuzz_srcs} ${CMAKE_CURRENT_SOURCE_DIR}/include/tb/canopen.h
      ${CMAKE_CURRENT_SOURCE_DIR}/src/co_internal.h
    COMMENT "Building libFuzzer target fuzz_canopen with ${TB_CLANG}"
    VERBATIM)
  add_custom_target(fuzz_canopen_build ALL DEPENDS ${fuzz_bin})
  set(fuzz_seeds ${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz_corpus)
  set(fuzz_work ${CMAKE_BINARY_DIR}/fuzz/canopen)
  # 20 s of fuzzing (label fuzz); new inputs go to the build folder, the seeds are read only.
  add_test(NAME fuzz_canopen
    COMMAND sh -c "mkdir -p '${fuzz_work}' && exec '${fuzz_bin}' -max_total_time=20 -timeout=5 -print_final_stats=1 '${fuzz_work}' '${fuzz_seeds}'")
  set_tests_properties(fuzz_canopen PROPERTIES TIMEOUT 120 LABELS fuzz)
  # A short run in the unit label: the seeds plus a few thousand mutations. libFuzzer
  # writes new inputs into its first corpus folder, so that is always in the build tree.
  add_test(NAME fuzz_canopen_smoke
    COMMAND sh -c "mkdir -p '${fuzz_work}-smoke' && exec '${fuzz_bin}' -runs=3000 -timeout=5 '${fuzz_work}-smoke' '${fuzz_seeds}'")
  set_tests_properties(fuzz_canopen_smoke PROPERTIES TIMEOUT 60 LABELS unit)
endif()

tb_add_test(bench_canopen SOURCES tests/bench_canopen.c DEPS tb_canopen LABELS bench TIMEOUT 120)
