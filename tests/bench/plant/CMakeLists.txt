# SPDX-License-Identifier: Apache-2.0
# Plant speed benchmark (label bench): tb_plant alone in lock-step on deploy/benches/vehicle.yaml,
# rigid and compliant shafts, beside the earlier solver and an empty loop timed in the same run;
# with valgrind, the same runs as instructions per control period (load-independent figures).
if(TARGET tb_plant AND TARGET tb_cli)
  add_executable(bench_plant_speed bench_plant_speed.c)
  set_target_properties(bench_plant_speed PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_link_libraries(bench_plant_speed PRIVATE tb_plant tb_cli tb_warnings tb_sanitizers m)
  set(vehicle ${PROJECT_SOURCE_DIR}/deploy/benches/vehicle.yaml)
  add_test(NAME bench_plant_speed COMMAND bench_plant_speed --bench ${vehicle})
  set_tests_properties(bench_plant_speed PROPERTIES LABELS bench TIMEOUT 300 RUN_SERIAL TRUE)
  find_program(TB_VALGRIND valgrind)
  if(TB_VALGRIND)
    add_test(NAME bench_plant_instructions
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/instructions.sh ${TB_VALGRIND}
              $<TARGET_FILE:bench_plant_speed> ${vehicle} 2 8)
    set_tests_properties(bench_plant_instructions PROPERTIES LABELS bench TIMEOUT 900)
  endif()
endif()
