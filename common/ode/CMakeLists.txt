# SPDX-License-Identifier: Apache-2.0
# tb_ode: SUNDIALS CVODE behind a wrapper that advances by one control period.
tb_add_library(tb_ode SOURCES src/ode.c
  DEPS tb_error
  PRIVATE_DEPS SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared
               SUNDIALS::sunlinsoldense_shared SUNDIALS::sunnonlinsolfixedpoint_shared Threads::Threads m)
tb_add_test(test_ode SOURCES tests/test_ode.c DEPS tb_ode)
