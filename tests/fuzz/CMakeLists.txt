# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
# The fuzz harnesses (docs/fuzzing.md): fuzz_<name>.cpp each define LLVMFuzzerTestOneInput.
# With LARA_BUILD_FUZZ (the `fuzz` preset, clang) each becomes a libFuzzer executable
# lara_fuzz_<name>; in the normal build each is linked with replay_main.cpp instead. Either way
# ctest replays the committed corpus/<name>/ (tests fuzz.<name>, label fuzz).
if(LARA_BUILD_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LARA_BUILD_FUZZ needs clang (libFuzzer); configure with the `fuzz` preset")
endif()

# The loaders under fuzz, shared by the binary harness and the seed writer.
add_library(lara_fuzz_targets STATIC binary_targets.cpp)
lara_target_defaults(lara_fuzz_targets)
target_link_libraries(lara_fuzz_targets PUBLIC lara::lara)

foreach(harness IN ITEMS binary experiment world)
  set(exe lara_fuzz_${harness})
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${harness})
  if(LARA_BUILD_FUZZ)
    add_executable(${exe} fuzz_${harness}.cpp)
    target_compile_options(${exe} PRIVATE -fsanitize=fuzzer)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    set(replay ${exe} -runs=0 ${corpus})  # libFuzzer runs every input of the corpus, then stops
  else()
    add_executable(${exe} fuzz_${harness}.cpp replay_main.cpp)
    set(replay ${exe} ${corpus})
  endif()
  lara_target_defaults(${exe})
  target_link_libraries(${exe} PRIVATE lara::lara)
  add_test(NAME fuzz.${harness} COMMAND ${replay})
  set_tests_properties(fuzz.${harness} PROPERTIES LABELS fuzz)
endforeach()
target_link_libraries(lara_fuzz_binary PRIVATE lara_fuzz_targets)

# Writes the binary and world seeds (make_seeds.cpp); built on request only.
add_executable(lara_fuzz_seeds EXCLUDE_FROM_ALL make_seeds.cpp)
lara_target_defaults(lara_fuzz_seeds)
target_link_libraries(lara_fuzz_seeds PRIVATE lara_fuzz_targets)
