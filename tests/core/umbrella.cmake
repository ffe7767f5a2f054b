# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
# cmake -DCXX=<compiler> -DSOURCE_DIR=<lara> -DINCLUDES=<dir;dir> -P umbrella.cmake
# Fails unless every header under include/lara/ is reachable from include/lara/lara.hpp: the
# compiler lists the headers the umbrella includes (-MM), and each one found on disk must be
# among them.
set(flags -std=c++17 -MM)
foreach(dir IN LISTS INCLUDES)
  list(APPEND flags -I${dir})
endforeach()
execute_process(COMMAND ${CXX} ${flags} -x c++ ${SOURCE_DIR}/include/lara/lara.hpp
                RESULT_VARIABLE code OUTPUT_VARIABLE deps ERROR_VARIABLE err)
if(NOT code EQUAL 0)
  message(FATAL_ERROR "the umbrella header does not preprocess:\n${err}")
endif()
string(REPLACE "\\\n" " " deps "${deps}")
file(GLOB_RECURSE headers RELATIVE ${SOURCE_DIR}/include ${SOURCE_DIR}/include/lara/*.hpp)
set(missing "")
foreach(h IN LISTS headers)
  string(FIND "${deps}" "include/${h}" at)
  if(at EQUAL -1)
    list(APPEND missing ${h})
  endif()
endforeach()
if(missing)
  message(FATAL_ERROR "not reachable from lara/lara.hpp: ${missing}")
endif()
list(LENGTH headers n)
message(STATUS "all ${n} public headers are reachable from lara/lara.hpp")
