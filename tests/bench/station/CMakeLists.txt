# SPDX-License-Identifier: Apache-2.0
# Station latency benchmark (label bench): rt_baseline and tb-station in real time, 20 s
# each here; the ten-minute run is bench_station.py without --seconds (docs/station.md).
if(TARGET rt_baseline AND TARGET standin_station AND TARGET tb-station AND TARGET tb-benchsim
   AND TARGET tb-master AND TARGET tb-recorder AND TARGET tbctl)
  add_test(NAME bench_station
    COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/bench_station.py --build ${CMAKE_BINARY_DIR}
            --src ${PROJECT_SOURCE_DIR} --seconds 20)
  set_tests_properties(bench_station PROPERTIES LABELS bench TIMEOUT 180 RUN_SERIAL TRUE)
endif()
