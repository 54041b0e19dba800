# SPDX-License-Identifier: Apache-2.0
# SocketCAN in User-Mode Linux: guest helper, test peers, the candump comparison (label uml).
add_executable(tb_uml_helper uml_helper.c)
target_link_libraries(tb_uml_helper PRIVATE tb_warnings tb_sanitizers)

add_executable(tb_can_pdo_peer pdo_peer.c)
target_link_libraries(tb_can_pdo_peer PRIVATE tb_can tb_warnings tb_sanitizers)

add_executable(tb_can_socketcan_checks socketcan_checks.c)
target_link_libraries(tb_can_socketcan_checks PRIVATE tb_can tb_warnings tb_sanitizers)

add_test(NAME uml_socketcan
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test-socketcan.sh ${CMAKE_BINARY_DIR}/bin
          ${CMAKE_CURRENT_BINARY_DIR}/uml_socketcan)
set_tests_properties(uml_socketcan PROPERTIES TIMEOUT 150 LABELS uml)
if(TB_SANITIZE)
  # ASan cannot map its shadow memory inside the UML guest (tried: the guest's programs
  # abort at start); the sanitizer build runs the unit tests, the normal build this one.
  set_tests_properties(uml_socketcan PROPERTIES DISABLED TRUE)
endif()

# The same master and device as two processes on the udpbus, on the host.
add_test(NAME udpbus_pdo_exchange
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test-udpbus.sh ${CMAKE_BINARY_DIR}/bin
          ${CMAKE_CURRENT_BINARY_DIR}/udpbus_pdo_exchange)
set_tests_properties(udpbus_pdo_exchange PROPERTIES TIMEOUT 60 LABELS integration)

# The comparison itself must be able to fail: it checks that it catches each kind of
# difference on made-up logs.
add_test(NAME uml_compare_selftest
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/compare-candump.py --self-test)
set_tests_properties(uml_compare_selftest PROPERTIES TIMEOUT 30 LABELS unit)
