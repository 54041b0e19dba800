# SPDX-License-Identifier: Apache-2.0
# Adds every folder below services/ that has a CMakeLists.txt.
tb_add_subdirectories()
