# SPDX-License-Identifier: Apache-2.0
# tb-benchsim: the simulated bench on the stations' CAN buses; its I/O-free core is tb_bsim.
add_library(tb_bsim STATIC sim.c)
target_include_directories(tb_bsim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tb_bsim PUBLIC tb_plant tb_canopen tb_can tb_signal tb_error
  PRIVATE tb_warnings tb_sanitizers m)
target_link_libraries(tb_bsim INTERFACE tb_sanitizers)

tb_add_program(tb-benchsim SOURCES main.c truth.c
  DEPS tb_bsim tb_cli tb_can tb_topics tb_ring tb_rt Threads::Threads m)
