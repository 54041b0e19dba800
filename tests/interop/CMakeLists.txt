# SPDX-License-Identifier: Apache-2.0
# Other vendors' DDS with the bench (label interop; skipped, 77, where Fast DDS is absent).
add_test(NAME interop_fastdds_writer
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_fastdds.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
          ${CMAKE_BINARY_DIR}/tests/interop-fastdds)
# The Fast DDS writer is a plain participant, so the bench runs insecure for it (secured
# Cyclone <-> Fast DDS fails in some directions, cyclonedds issue 1547; docs/security.md).
set_tests_properties(interop_fastdds_writer PROPERTIES LABELS interop TIMEOUT 300
  SKIP_RETURN_CODE 77 ENVIRONMENT TB_INSECURE=1)
