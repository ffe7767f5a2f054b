# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
# A consumer of an installed lara (CMAKE_PREFIX_PATH points at the install prefix).
cmake_minimum_required(VERSION 3.22)
project(lara_find_package_consumer LANGUAGES CXX)
find_package(lara 0.1 REQUIRED CONFIG)
add_executable(consumer ../consumer.cpp)
target_link_libraries(consumer PRIVATE lara::lara)
