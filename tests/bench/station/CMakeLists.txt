# SPDX-License-Identifier: Apache-2.0
# Station latency benchmark (label bench): rt_baseline and tb-station in real time, 20 s
# each here; the ten-minute run is bench_station.py without --seconds (docs/station.md).
# It needs programs from several folders, some configured after this one: full builds only.
if(NOT TB_ONLY)
  add_test(NAME bench_station
    COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/bench_station.py --build ${CMAKE_BINARY_DIR}
            --src ${PROJECT_SOURCE_DIR} --seconds 20)
  set_tests_properties(bench_station PROPERTIES LABELS bench TIMEOUT 180 RUN_SERIAL TRUE)
endif()
