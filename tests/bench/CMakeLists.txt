# SPDX-License-Identifier: Apache-2.0
# Benchmarks (label bench): figures, not pass/fail timing.
add_executable(rt_baseline rt_baseline.c)
set_target_properties(rt_baseline PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_link_libraries(rt_baseline PRIVATE tb_rt tb_cli tb_warnings tb_sanitizers)
add_test(NAME bench_rt_baseline COMMAND rt_baseline --seconds 10)
set_tests_properties(bench_rt_baseline PROPERTIES LABELS bench TIMEOUT 60)

# Benchmarks of components, one folder each.
tb_add_subdirectories()
