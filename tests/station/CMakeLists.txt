# SPDX-License-Identifier: Apache-2.0
# tb-station integration tests: the real station processes against tb-benchsim in lock-step
# on the udpbus, each case on a DDS domain, partition and bus names of its own (parallel-safe).
if(TARGET tb-station AND TARGET tb-benchsim AND TARGET tb-master AND TARGET tb-recorder
   AND TARGET tbctl)
  foreach(case torque inertia road-load silent-node bus-off drive-fault stuck-sensor
          torque-spike overspeed overtorque tracking-error master-lost rejected late-start
          restart-idle bad-input)
    add_test(NAME station_${case}
      COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_station.py ${CMAKE_BINARY_DIR}/bin
              ${PROJECT_SOURCE_DIR} ${case})
    set_tests_properties(station_${case} PROPERTIES LABELS integration TIMEOUT 240)
  endforeach()
  # On the wall clock (tb-benchsim --clock realtime, tests/master's stand-in station as the
  # right side): one at a time, so that no other test's load adds overruns.
  if(TARGET standin_station)
    foreach(case overruns ring-overflow)
      add_test(NAME station_${case}
        COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_station.py ${CMAKE_BINARY_DIR}/bin
                ${PROJECT_SOURCE_DIR} ${case})
      set_tests_properties(station_${case} PROPERTIES LABELS integration TIMEOUT 240
                           RUN_SERIAL TRUE)
    endforeach()
  endif()
endif()
