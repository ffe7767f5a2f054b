# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
# Compile settings for lara's own targets only (never global flags): warnings, and no floating
# point contraction so that seeded runs are bit-identical whatever the compiler chooses to fuse.
if(NOT TARGET lara_build_flags)
  add_library(lara_build_flags INTERFACE)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(lara_build_flags INTERFACE -Wall -Wextra -Wpedantic -ffp-contract=off)
  elseif(MSVC)
    target_compile_options(lara_build_flags INTERFACE /W4 /fp:precise)
  endif()
endif()

# lara_target_defaults(<target>): C++17 and the project's build flags, privately.
function(lara_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_17)
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:lara_build_flags>)
endfunction()
