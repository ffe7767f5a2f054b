# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
# One Catch2 executable per area (tests/<area>/), discovered into ctest with the area as label,
# plus the command-line and package-consumer tests.
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(lara_test_main STATIC main.cpp)
target_link_libraries(lara_test_main PUBLIC Catch2::Catch2)
lara_target_defaults(lara_test_main)

# lara_add_test_area(<area> <sources>...): the executable lara_test_<area>, its tests named
# "<area>.<test case>" and labelled <area>.
function(lara_add_test_area area)
  add_executable(lara_test_${area} ${ARGN})
  lara_target_defaults(lara_test_${area})
  target_link_libraries(lara_test_${area} PRIVATE lara::lara lara_test_main)
  target_compile_definitions(lara_test_${area} PRIVATE
    LARA_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  catch_discover_tests(lara_test_${area} TEST_PREFIX "${area}." DISCOVERY_MODE PRE_TEST
                       PROPERTIES LABELS ${area})
endfunction()

# LARA_TEST_AREAS limits the executables built to some areas (the ThreadSanitizer preset builds
# only "threads", so that its build stays small); empty builds every area.
set(LARA_TEST_AREAS "" CACHE STRING "Test areas (tests/<area>/) to build, ;-separated; empty: every area")
file(GLOB lara_test_dirs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} *)
foreach(area IN LISTS lara_test_dirs)
  if(LARA_TEST_AREAS AND NOT area IN_LIST LARA_TEST_AREAS)
    continue()
  endif()
  if(NOT area STREQUAL "consumer" AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

# --- The command-line runner: exit codes and messages -----------------------------------------
if(TARGET lara_cli)
  function(lara_cli_test name code regex)
    add_test(NAME cli.${name} COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:lara_cli>
             "-DARGS=${ARGN}" -DEXPECT_CODE=${code} "-DEXPECT_REGEX=${regex}"
             -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.cmake)
    set_tests_properties(cli.${name} PROPERTIES LABELS cli)
  endfunction()
  lara_cli_test(run_lqr 0 "steps: 200  outcome: truncated\ncost: 1\\.4394" run double-integrator --agent lqr)
  lara_cli_test(run_zero 0 "cost: 10\\.000000" run double-integrator --agent zero)
  lara_cli_test(list 0 "  double-integrator: [^\n]*\n    agents: lookahead, lqr, sarsa, value-iteration, zero\n.*      mass              = 1 kg +> 0\n.*  pendulum: [^\n]*\n.*    presets: swingup, gymnasium-v1, doya\n" list)
  lara_cli_test(show_problem 0 "^problem pendulum: [^\n]*\n.*preset doya: gravity = 9.8, max_torque = 5, [^\n]*\n.*  max_torque +number +3 +> 0 +N m +[|]tau[|] <= max_torque\n"
                show pendulum)
  lara_cli_test(unknown_problem 2 "^lara: error: unknown problem 'moon-lander'; known problems: double-integrator, double-integrator-unknown-mass, integrator-unknown-gain, mars-rover, pendulum[^\n]*\n$"
                run moon-lander)
  lara_cli_test(unknown_agent 2 "^lara: error: unknown agent 'oracle'; known agents: active-rover, automaton, belief-value-iteration, cautious, certainty-equivalence, dual, hand-cases, learning-momentum, lookahead, lqr, [^\n]*\n$"
                run double-integrator --agent oracle)
  lara_cli_test(inapplicable_agent 2 "^lara: error: agent 'lqr' needs a linear problem[^\n]*\n$" run pendulum --agent lqr)
  lara_cli_test(substeps_out_of_range 2 "^lara: error: substeps must be in \\[1, 1000\\], got 2000000000\n$"
                run double-integrator --substeps 2000000000)
  lara_cli_test(unknown_option 2 "^lara: error: [^\n]*--frobnicate[^\n]*\n$" run double-integrator --frobnicate)
  lara_cli_test(bad_integrator 2 "^lara: error: --integrator must be one of[^\n]*'leapfrog'[^\n]*\n$"
                run double-integrator --integrator leapfrog)
  lara_cli_test(no_subcommand 2 "^lara: error: A subcommand is required[^\n]*\n$" "")

  # Experiment files through the runner, and `lara show` on the results folder.
  set(cli_results ${CMAKE_CURRENT_BINARY_DIR}/cli-results)
  lara_cli_test(run_experiment 0 "2 replications x 3 trials[^\n]*\n.*\n     3    2       200.00       0.00       1.4394"
                run ${PROJECT_SOURCE_DIR}/experiments/double-integrator-lqr.toml --out ${cli_results}
                --replications 2 --trials 3 --jobs 2)
  set_tests_properties(cli.run_experiment PROPERTIES FIXTURES_SETUP cli_results)
  lara_cli_test(show 0 "^ trial    n        steps[^\n]*\n     1    2       200.00" show ${cli_results})
  set_tests_properties(cli.show PROPERTIES FIXTURES_REQUIRED cli_results)
  lara_cli_test(show_missing 2 "^lara: error: [^\n]*no-results' is not a folder[^\n]*\n$" show ${CMAKE_CURRENT_BINARY_DIR}/no-results)
  lara_cli_test(bad_experiment_key 2 "^lara: error: [^\n]*bad-key.toml:3: unknown key 'experiment.trails'\n$"
                run ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad-key.toml)
  lara_cli_test(bad_experiment_value 2 "^lara: error: [^\n]*bad-value.toml:3: experiment.trials must be in \\[1, 1000000\\], got 0\n$"
                run ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad-value.toml)
  lara_cli_test(missing_experiment 2 "^lara: error: no-such.toml: no such experiment file\n$" run no-such.toml)
  lara_cli_test(resume_without_run 2 "^lara: error: --resume: no earlier run[^\n]*\n$"
                run ${PROJECT_SOURCE_DIR}/experiments/double-integrator-lqr.toml --resume
                --out ${CMAKE_CURRENT_BINARY_DIR}/never-run)
endif()

# --- The package as a consumer sees it ---------------------------------------------------------
set(LARA_CONSUMER_OPTIONS
  -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
  -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
  "-DCMAKE_CXX_FLAGS=${CMAKE_CXX_FLAGS}"
  "-DCMAKE_EXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}")
set(LARA_CONSUMER_BIN ${CMAKE_CURRENT_BINARY_DIR}/consumer)

if(LARA_INSTALL)
  add_test(NAME consumer.install
           COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${LARA_CONSUMER_BIN}/prefix)
  set_tests_properties(consumer.install PROPERTIES FIXTURES_SETUP lara_installed LABELS consumer)
  add_test(NAME consumer.find_package
           COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test
             ${CMAKE_CURRENT_SOURCE_DIR}/consumer/find_package ${LARA_CONSUMER_BIN}/find_package
             --build-generator ${CMAKE_GENERATOR} --build-makeprogram ${CMAKE_MAKE_PROGRAM}
             --build-options ${LARA_CONSUMER_OPTIONS} -DCMAKE_PREFIX_PATH=${LARA_CONSUMER_BIN}/prefix
             --test-command consumer)
  set_tests_properties(consumer.find_package PROPERTIES FIXTURES_REQUIRED lara_installed LABELS consumer)
endif()

add_test(NAME consumer.add_subdirectory
         COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test
           ${CMAKE_CURRENT_SOURCE_DIR}/consumer/add_subdirectory ${LARA_CONSUMER_BIN}/add_subdirectory
           --build-generator ${CMAKE_GENERATOR} --build-makeprogram ${CMAKE_MAKE_PROGRAM}
           --build-options ${LARA_CONSUMER_OPTIONS} -DLARA_SOURCE_DIR=${PROJECT_SOURCE_DIR}
           --test-command consumer)
set_tests_properties(consumer.add_subdirectory PROPERTIES LABELS consumer)
