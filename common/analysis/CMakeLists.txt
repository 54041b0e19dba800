# SPDX-License-Identifier: Apache-2.0
# tb_analysis: I/O-free run analysis (slopes, load test, slope test, bands, shifts, response time).
tb_add_library(tb_analysis SOURCES src/fit.c src/vehicle_tests.c src/response.c src/sides.c src/filter.c DEPS tb_error PRIVATE_DEPS m)
tb_add_test(test_analysis SOURCES tests/test_analysis.c DEPS tb_analysis LABELS unit TIMEOUT 60)
tb_add_test(test_analysis_sides SOURCES tests/test_sides.c DEPS tb_analysis LABELS unit TIMEOUT 60)
tb_add_test(bench_analysis SOURCES tests/bench_analysis.c DEPS tb_analysis LABELS bench TIMEOUT 120)
tb_add_test(test_analysis_filter SOURCES tests/test_filter.c DEPS tb_analysis m LABELS unit TIMEOUT 60)
