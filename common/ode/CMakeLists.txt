# SPDX-License-Identifier: Apache-2.0
# tb_ode: SUNDIALS CVODE and ARKODE behind a wrapper that advances by one control period.
tb_add_library(tb_ode SOURCES src/ode.c src/dense.c src/vector.c
  DEPS tb_error
  PRIVATE_DEPS SUNDIALS::cvode_shared SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared
               SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
               SUNDIALS::sunnonlinsolfixedpoint_shared Threads::Threads m)
tb_add_test(test_ode SOURCES tests/test_ode.c DEPS tb_ode)
# The test checks the private dense solver and vectors (src/) against SUNDIALS' own.
target_include_directories(test_ode PRIVATE src)
target_link_libraries(test_ode PRIVATE SUNDIALS::nvecserial_shared SUNDIALS::cvode_shared)
# The compiled kernels that stand in for the packaged SUNDIALS ones: vectorised loops.
set_source_files_properties(src/dense.c src/vector.c PROPERTIES
  COMPILE_OPTIONS "$<$<NOT:$<CONFIG:Debug>>:-O3>")
