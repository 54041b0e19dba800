# SPDX-License-Identifier: Apache-2.0
# The DDS wire types, compiled once by idlc into tb_idl, which every service links.
idlc_generate(TARGET tb_idl_gen FILES ${CMAKE_CURRENT_SOURCE_DIR}/tb.idl WARNINGS no-implicit-extensibility)
add_library(tb_idl STATIC)
target_link_libraries(tb_idl PRIVATE tb_idl_gen tb_sanitizers PUBLIC CycloneDDS::ddsc)
target_include_directories(tb_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
