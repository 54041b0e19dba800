# SPDX-License-Identifier: Apache-2.0
# tb-station integration tests: the real station processes against tb-benchsim in lock-step
# on the udpbus, each case on a DDS domain, partition and bus names of its own (parallel-safe).
if(TARGET tb-station AND TARGET tb-benchsim AND TARGET tb-master AND TARGET tb-recorder
   AND TARGET tbctl)
  foreach(case torque inertia road-load silent-node bus-off drive-fault stuck-sensor
          torque-spike overspeed overtorque tracking-error master-lost rejected late-start
          restart-idle bad-input estop-race)
    add_test(NAME station_${case}
      COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_station.py ${CMAKE_BINARY_DIR}/bin
              ${PROJECT_SOURCE_DIR} ${case})
    set_tests_properties(station_${case} PROPERTIES LABELS integration TIMEOUT 240)
  endforeach()
  # On the wall clock (tb-benchsim --clock realtime, tests/master's stand-in station as the
  # right side), label realtime: one at a time, so that no other test's load adds overruns;
  # each qualifies the machine with rt_baseline beside it (tests/lib/rtqual.py) and exits
  # 77 (skipped) where the machine does not hold 1 kHz.
  if(TARGET standin_station AND TARGET rt_baseline)
    foreach(case overruns ring-overflow)
      add_test(NAME station_${case}
        COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_station.py ${CMAKE_BINARY_DIR}/bin
                ${PROJECT_SOURCE_DIR} ${case})
      set_tests_properties(station_${case} PROPERTIES LABELS realtime TIMEOUT 240
                           RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
    endforeach()
  endif()
  # Unknown enum values on the wire, refused with their number (issue 15 item 3).
  add_executable(wire_enum_hostile wire_enum_hostile.c)
  set_target_properties(wire_enum_hostile PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_link_libraries(wire_enum_hostile PRIVATE tb_topics tb_warnings tb_sanitizers)
  add_test(NAME station_unknown_enums
    COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_wire_enums.py ${CMAKE_BINARY_DIR}/bin
            ${PROJECT_SOURCE_DIR} unknown-enums)
  set_tests_properties(station_unknown_enums PROPERTIES LABELS integration TIMEOUT 120)
  add_executable(estop_race estop_race.c)
  set_target_properties(estop_race PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_link_libraries(estop_race PRIVATE tb_topics tb_warnings tb_sanitizers)
  # systemd notify: READY=1 after the CANopen start-up, the watchdog fed on progress.
  add_test(NAME station_systemd_notify
    COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_notify.py ${CMAKE_BINARY_DIR}/bin
            ${PROJECT_SOURCE_DIR})
  set_tests_properties(station_systemd_notify PROPERTIES LABELS integration TIMEOUT 60)
endif()
