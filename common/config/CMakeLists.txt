# SPDX-License-Identifier: Apache-2.0
# tb_config: YAML files (libyaml) as a node tree with lines, typed getters with ranges.
tb_add_library(tb_config SOURCES src/config.c DEPS tb_error PRIVATE_DEPS PkgConfig::YAML)
tb_add_test(test_config SOURCES tests/test_config.c DEPS tb_config LABELS unit TIMEOUT 60)
