# SPDX-License-Identifier: Apache-2.0
# Tests across "PCs": network namespaces joined by veth, multicast discovery.
add_test(NAME multipc_samples_cross_veth
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_two_pcs.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
set_tests_properties(multipc_samples_cross_veth PROPERTIES LABELS integration TIMEOUT 90
  SKIP_RETURN_CODE 77)
