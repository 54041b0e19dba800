# SPDX-License-Identifier: Apache-2.0
# tb_topics: DDS topic names, types and QoS in one place, over the generated tb_idl.
tb_add_library(tb_topics SOURCES src/topics.c DEPS tb_idl tb_error CycloneDDS::ddsc)
tb_add_test(test_topics SOURCES tests/test_topics.c DEPS tb_topics TIMEOUT 60)
