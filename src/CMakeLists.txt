# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
# The compiled core of lara::lara: the non-template hot loops, the explicit instantiations of the
# common templates, and everything that touches Box2D or nanoflann. Each area lists its own
# sources in src/<area>/sources.cmake so that areas can grow independently.

add_library(lara STATIC)
add_library(lara::lara ALIAS lara)
lara_target_defaults(lara)
set_target_properties(lara PROPERTIES
  POSITION_INDEPENDENT_CODE ON   # the Python extension links this library
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME lara)

configure_file(${PROJECT_SOURCE_DIR}/cmake/version.hpp.in
               ${PROJECT_BINARY_DIR}/generated/include/lara/version.hpp @ONLY)

target_include_directories(lara PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lara PUBLIC Eigen3::Eigen)
# LARA_ASSERT is on in Debug (no NDEBUG) and, through this definition, in RelWithDebInfo.
target_compile_definitions(lara PUBLIC $<$<CONFIG:RelWithDebInfo>:LARA_ENABLE_ASSERTS>)

# Every src/<area>/sources.cmake sets LARA_AREA_SOURCES (relative to its folder) and may find
# and link the area's private dependencies.
file(GLOB LARA_AREA_FILES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS */sources.cmake)
set(LARA_ALL_SOURCES "")
foreach(area_file IN LISTS LARA_AREA_FILES)
  get_filename_component(area ${area_file} DIRECTORY)
  set(LARA_AREA_SOURCES "")
  include(${CMAKE_CURRENT_SOURCE_DIR}/${area}/sources.cmake)
  list(TRANSFORM LARA_AREA_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/${area}/)
  target_sources(lara PRIVATE ${LARA_AREA_SOURCES})
  list(APPEND LARA_ALL_SOURCES ${LARA_AREA_SOURCES})
endforeach()

# The built-in registry entries: every `LARA_REGISTRATION(id)` line of the sources above is
# called from one generated register_builtins() (core/registry.hpp), so that the linker keeps
# each registering object file of the static library. Regenerated whenever a source changes;
# the file is rewritten only when its contents change.
set(LARA_REGISTRATIONS_CPP ${PROJECT_BINARY_DIR}/generated/src/registrations.cpp)
add_custom_command(
  OUTPUT ${LARA_REGISTRATIONS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${LARA_REGISTRATIONS_CPP} "-DSOURCES=${LARA_ALL_SOURCES}"
          -P ${PROJECT_SOURCE_DIR}/cmake/laraRegistrations.cmake
  DEPENDS ${LARA_ALL_SOURCES} ${PROJECT_SOURCE_DIR}/cmake/laraRegistrations.cmake
  COMMENT "Collecting lara's built-in registrations"
  VERBATIM)
target_sources(lara PRIVATE ${LARA_REGISTRATIONS_CPP})
