cmake_minimum_required(VERSION 3.20)

# The version lives in include/dynroute/version.hpp only.
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/include/dynroute/version.hpp" _dynroute_version_lines
     REGEX "^#define DYNROUTE_VERSION_(MAJOR|MINOR|PATCH) [0-9]+$")
foreach(_part MAJOR MINOR PATCH)
  string(REGEX MATCH "DYNROUTE_VERSION_${_part} ([0-9]+)" _ "${_dynroute_version_lines}")
  set(_dynroute_version_${_part} "${CMAKE_MATCH_1}")
endforeach()

project(dynroute
  VERSION ${_dynroute_version_MAJOR}.${_dynroute_version_MINOR}.${_dynroute_version_PATCH}
  DESCRIPTION "Header-only C++20 library for dynamic multi-vehicle route planning on road networks"
  LANGUAGES CXX)

if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(DYNROUTE_IS_TOP_LEVEL ON)
else()
  set(DYNROUTE_IS_TOP_LEVEL OFF)
endif()

option(DYNROUTE_BUILD_TESTS "Build dynroute's tests" ${DYNROUTE_IS_TOP_LEVEL})
option(DYNROUTE_BUILD_EXAMPLES "Build dynroute's examples and tools" ${DYNROUTE_IS_TOP_LEVEL})
option(DYNROUTE_BUILD_BENCHMARKS "Build dynroute's benchmarks" ${DYNROUTE_IS_TOP_LEVEL})
option(DYNROUTE_INSTALL "Generate dynroute's install rules" ${DYNROUTE_IS_TOP_LEVEL})
option(DYNROUTE_BUILD_PYTHON "Build the Python module dynroute (pybind11)" ${DYNROUTE_IS_TOP_LEVEL})

include(GNUInstallDirs)
include(cmake/dynrouteTargets.cmake)

if(DYNROUTE_IS_TOP_LEVEL)
  include(cmake/dynrouteDeveloper.cmake)
endif()

# dynroute_skip(text): a part of the build is left out because a package is missing: a message,
# or, under CI=true (where every test must run), a configure error.
function(dynroute_skip text)
  if("$ENV{CI}" STREQUAL "true")
    message(FATAL_ERROR "dynroute: CI=true, but ${text}")
  endif()
  message(STATUS "dynroute: ${text}")
endfunction()

if(DYNROUTE_BUILD_EXAMPLES OR DYNROUTE_BUILD_TESTS)
  include(examples/targets.cmake)
endif()
if(DYNROUTE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(DYNROUTE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(DYNROUTE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DYNROUTE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(DYNROUTE_INSTALL)
  include(cmake/dynrouteInstall.cmake)
endif()
