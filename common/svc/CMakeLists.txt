# SPDX-License-Identifier: Apache-2.0
# tb_svc: the plumbing every program shares (stop-signal thread and 128+signo, tb_rt's clocks,
# JSON strings through jansson, the wire enums' names, --version, the error-message helper).
tb_add_library(tb_svc SOURCES src/signals.c src/json.c src/names.c src/svc.c
  DEPS tb_error tb_rt Threads::Threads PRIVATE_DEPS PkgConfig::JANSSON)
set_property(SOURCE src/svc.c APPEND PROPERTY COMPILE_DEFINITIONS TB_VERSION="${PROJECT_VERSION}")

# names.c checks its tables against the IDL and the libraries' enums against the IDL's at
# compile time. It needs their headers only: include directories, no link, so that programs
# without DDS (tb-vehicle, tb-ctlsim) do not load it. add_dependencies: tb.h is generated.
target_include_directories(tb_svc PRIVATE $<TARGET_PROPERTY:tb_idl,INTERFACE_INCLUDE_DIRECTORIES>)
add_dependencies(tb_svc tb_idl)
foreach(lib station safety scenario)
  if(TARGET tb_${lib}) # absent in a TB_ONLY build without it: that check is left out
    string(TOUPPER ${lib} LIB)
    target_include_directories(tb_svc PRIVATE
      $<TARGET_PROPERTY:tb_${lib},INTERFACE_INCLUDE_DIRECTORIES>)
    target_compile_definitions(tb_svc PRIVATE TB_SVC_CHECK_${LIB})
  endif()
endforeach()

tb_add_test(test_svc SOURCES tests/test_svc.c DEPS tb_svc tb_idl PkgConfig::JANSSON TIMEOUT 30)
