# SPDX-License-Identifier: Apache-2.0
# The test helpers' own test (label unit): rtqual's limits, allowances and exit codes, and
# ctest_junit's summary, on made-up figures and a made-up JUnit file.
add_test(NAME test_lib_helpers COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_lib.py)
set_tests_properties(test_lib_helpers PROPERTIES LABELS unit TIMEOUT 60)
