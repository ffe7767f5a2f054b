# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
# Install rules: headers, the library, and the package config that find_package(lara) reads.
include(CMakePackageConfigHelpers)

set(LARA_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/lara CACHE STRING
    "Where the package config files are installed, relative to the prefix")

install(TARGETS lara EXPORT laraTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/lara DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_BINARY_DIR}/generated/include/lara/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lara)
install(EXPORT laraTargets NAMESPACE lara:: DESTINATION ${LARA_CMAKE_DIR})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/laraConfig.cmake.in
  ${PROJECT_BINARY_DIR}/laraConfig.cmake INSTALL_DESTINATION ${LARA_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/laraConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/laraConfig.cmake ${PROJECT_BINARY_DIR}/laraConfigVersion.cmake
        DESTINATION ${LARA_CMAKE_DIR})
