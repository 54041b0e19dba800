# SPDX-License-Identifier: Apache-2.0
# tb_scenario: scenario files into steps, criteria and a report section; the master's step
# sequencer as a pure state machine (no DDS, no clock).
tb_add_library(tb_scenario SOURCES src/scenario.c src/sequencer.c src/pace.c
  src/command.c
  DEPS tb_error tb_vehicle tb_vehicle_file PRIVATE_DEPS tb_config m)
tb_add_test(test_scenario_file SOURCES tests/test_scenario_file.c DEPS tb_scenario
  LABELS unit TIMEOUT 60)
tb_add_test(test_scenario_seq SOURCES tests/test_scenario_seq.c DEPS tb_scenario
  LABELS unit TIMEOUT 60)
tb_add_test(test_scenario_pace SOURCES tests/test_scenario_pace.c DEPS tb_scenario
  LABELS unit TIMEOUT 60)
