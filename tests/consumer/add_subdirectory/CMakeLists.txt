# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
# A consumer that vendors lara's source tree (LARA_SOURCE_DIR) with add_subdirectory.
cmake_minimum_required(VERSION 3.22)
project(lara_add_subdirectory_consumer LANGUAGES CXX)
add_subdirectory(${LARA_SOURCE_DIR} lara-build)
add_executable(consumer ../consumer.cpp)
target_link_libraries(consumer PRIVATE lara::lara)
