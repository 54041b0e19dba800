# SPDX-License-Identifier: Apache-2.0
# DDS Security on the real programs (docs/security.md): refusals seen by a probe that is not
# one of ours by role, and the tb-security tool itself.
add_executable(sec_probe sec_probe.c)
set_target_properties(sec_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_link_libraries(sec_probe PRIVATE tb_topics tb_warnings tb_sanitizers)

if(TARGET tb-station AND TARGET tb-benchsim AND TARGET tb-master)
  add_test(NAME security_refusals
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_security.sh ${CMAKE_BINARY_DIR}/bin
            ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/tests/sec_probe ${CMAKE_BINARY_DIR}/security
            "${TB_DDS_SECURITY_LIBDIR}")
  set_tests_properties(security_refusals PROPERTIES LABELS integration TIMEOUT 180)
endif()

# The cost of security on station -> recorder, plain against secured (printed figures).
add_executable(sec_cost sec_cost.c)
set_target_properties(sec_cost PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_link_libraries(sec_cost PRIVATE tb_topics tb_warnings tb_sanitizers)
add_test(NAME bench_security_cost
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench_security_cost.sh ${CMAKE_BINARY_DIR}/tests/sec_cost
          ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/security)
set_tests_properties(bench_security_cost PROPERTIES LABELS bench TIMEOUT 120)

# tb-security alone (openssl, no DDS) and the rule that every participant is made secured.
add_test(NAME security_tool
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_tool.sh ${CMAKE_BINARY_DIR}/bin/tb-security ${PROJECT_SOURCE_DIR})
set_tests_properties(security_tool PROPERTIES LABELS unit TIMEOUT 60)
