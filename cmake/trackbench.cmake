# SPDX-License-Identifier: Apache-2.0
# Build helpers: warning and sanitizer options as INTERFACE targets, and one way to add
# libraries, programs and cmocka tests so that every target is built the same way.

add_library(tb_warnings INTERFACE)
target_compile_options(tb_warnings INTERFACE
  -Wall -Wextra -Wshadow -Wconversion -Wsign-conversion -Wpointer-arith
  -Wstrict-prototypes -Wmissing-prototypes -Wformat=2 -Wundef -Wvla
  $<$<BOOL:${TB_WERROR}>:-Werror>)
target_compile_definitions(tb_warnings INTERFACE _GNU_SOURCE)

add_library(tb_sanitizers INTERFACE)
if(TB_SANITIZE)
  target_compile_options(tb_sanitizers INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(tb_sanitizers INTERFACE -fsanitize=address,undefined)
endif()

# tb_add_library(NAME SOURCES... [DEPS targets...]): a static library in common/<lib>
# with its public headers in include/ and private ones in src/.
function(tb_add_library name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${A_SOURCES})
  target_include_directories(${name}
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(${name} PUBLIC ${A_DEPS} PRIVATE ${A_PRIVATE_DEPS} tb_warnings tb_sanitizers)
  target_link_libraries(${name} INTERFACE tb_sanitizers)
endfunction()

# tb_add_program(NAME SOURCES... [DEPS targets...]): a program in build/bin, installed, and
# listed in the global property TB_PROGRAMS (tests/programs checks that each answers
# --version and --help).
function(tb_add_program name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  set_property(GLOBAL APPEND PROPERTY TB_PROGRAMS ${name})
  target_link_libraries(${name} PRIVATE ${A_DEPS} tb_warnings tb_sanitizers)
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

# tb_add_test(NAME SOURCES... DEPS targets... [LABELS unit] [TIMEOUT s] [ARGS ...]):
# a cmocka test binary registered with ctest once per case, as NAME.CASE, so that a failure
# names its case: the cases are the cmocka_unit_test*(CASE...) entries of its sources (read
# at configure time, which reruns when a source changes), and TB_TEST_CASE=CASE selects one
# (cmake/cmocka_case.c). A binary with no such entries is registered once, as NAME.
function(tb_add_test name)
  cmake_parse_arguments(A "" "TIMEOUT" "SOURCES;DEPS;LABELS;ARGS" ${ARGN})
  if(NOT A_LABELS)
    set(A_LABELS unit)
  endif()
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 60)
  endif()
  add_executable(${name} ${A_SOURCES} ${PROJECT_SOURCE_DIR}/cmake/cmocka_case.c)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_link_libraries(${name} PRIVATE ${A_DEPS} PkgConfig::CMOCKA tb_warnings tb_sanitizers m)
  set(cases "")
  foreach(src IN LISTS A_SOURCES)
    get_filename_component(path ${src} ABSOLUTE)
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${path})
    file(STRINGS ${path} lines REGEX "cmocka_unit_test[a-z_]*\\([A-Za-z_0-9]+")
    foreach(line IN LISTS lines)
      string(REGEX MATCHALL "cmocka_unit_test[a-z_]*\\([A-Za-z_0-9]+" hits "${line}")
      foreach(hit IN LISTS hits)
        string(REGEX REPLACE ".*\\(" "" case "${hit}")
        list(APPEND cases ${case})
      endforeach()
    endforeach()
  endforeach()
  list(REMOVE_DUPLICATES cases)
  set(env "TB_SOURCE_DIR=${PROJECT_SOURCE_DIR};TB_BINARY_DIR=${CMAKE_BINARY_DIR}")
  if(NOT cases)
    add_test(NAME ${name} COMMAND ${name} ${A_ARGS})
    set_tests_properties(${name} PROPERTIES TIMEOUT ${A_TIMEOUT} LABELS "${A_LABELS}"
      ENVIRONMENT "${env}")
    return()
  endif()
  foreach(case IN LISTS cases)
    add_test(NAME ${name}.${case} COMMAND ${name} ${A_ARGS})
    set_tests_properties(${name}.${case} PROPERTIES TIMEOUT ${A_TIMEOUT} LABELS "${A_LABELS}"
      ENVIRONMENT "${env};TB_TEST_CASE=${case}"
      # cmocka prints "0 test(s) run" and passes when the filter matched nothing
      FAIL_REGULAR_EXPRESSION "\\[==========\\] 0 test\\(s\\) run")
  endforeach()
endfunction()
