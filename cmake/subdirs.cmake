# SPDX-License-Identifier: Apache-2.0
# tb_add_subdirectories(): add every immediate subfolder that has a CMakeLists.txt, in
# name order. Target names resolve at generate time, so the order does not matter.
# TB_ONLY (a list of folder names, empty for all) restricts the build to those folders,
# for working on a few libraries while others are being changed.
set(TB_ONLY "" CACHE STRING "Build only these common/, services/ and tests/ folders (empty: all)")

function(tb_add_subdirectories)
  file(GLOB children RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
  list(SORT children)
  foreach(child ${children})
    get_filename_component(dir ${child} DIRECTORY)
    if(TB_ONLY AND NOT dir IN_LIST TB_ONLY)
      continue()
    endif()
    add_subdirectory(${dir})
  endforeach()
endfunction()
