# SPDX-License-Identifier: Apache-2.0
# tb-benchsim tests: the core in one process (unit), the service with a CANopen test master
# as separate processes on the udpbus (integration).
tb_add_test(test_bsim SOURCES test_bsim.c DEPS tb_bsim tb_plant LABELS unit TIMEOUT 60)
