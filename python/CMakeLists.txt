# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
# The extension module lara._core: one binding translation unit per area, one PYBIND11_MODULE.
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

pybind11_add_module(_core MODULE
  src/module.cpp
  src/bind_core.cpp
  src/bind_episode.cpp
  src/bind_sim.cpp
  src/bind_experiment.cpp
  src/bind_world.cpp
  src/bind_nav.cpp
  src/bind_approx.cpp
  src/bind_memory.cpp
  src/bind_learn.cpp
  src/bind_gym.cpp src/bind_gymnasium.cpp src/bind_belief.cpp src/bind_mars.cpp src/errors.cpp)
lara_target_defaults(_core)
target_link_libraries(_core PRIVATE lara::lara)
# The command line inside the interpreter (lara._core._cli): `python -m lara run` of a
# gymnasium:<id> problem runs it here, where the Python-made problems are registered.
if(TARGET lara_cli_lib)
  target_link_libraries(_core PRIVATE lara_cli_lib)
  target_compile_definitions(_core PRIVATE LARA_PYTHON_HAS_CLI=1)
endif()
target_compile_definitions(_core PRIVATE LARA_PYTHON_VERSION="${PROJECT_VERSION}")
# lara is compiled with -fPIC, so inside the extension every call between lara's own functions
# would go through the PLT; binding them at link time gives the runner the CLI's speed
# (bench/bench_python.py run).
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  target_link_options(_core PRIVATE "LINKER:-Bsymbolic-functions")
endif()

if(SKBUILD)
  install(TARGETS _core LIBRARY DESTINATION lara)
endif()
