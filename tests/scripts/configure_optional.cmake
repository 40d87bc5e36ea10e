# cmake -DSOURCE=<dynroute src> -DWORK=<scratch dir> -DGENERATOR=<generator> -P configure_optional.cmake
# Installing as a user would, with only a compiler, CMake and Eigen: with every optional package
# hidden (CMAKE_DISABLE_FIND_PACKAGE_<Name>) the default configure, build and install succeed and
# say what they skipped; then each package hidden alone still configures.
set(optional benchmark Boost igraph doctest CLI11 nlohmann_json pugixml ZLIB PkgConfig Python3
    pybind11)
file(REMOVE_RECURSE "${WORK}")
function(configure dir)
  # Without CI=true: here missing packages are the point, not a CI machine set up wrong.
  execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=CI
                          ${CMAKE_COMMAND} -S "${SOURCE}" -B "${dir}" -G "${GENERATOR}" ${ARGN}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "configure failed with ${ARGN}:\n${out}\n${err}")
  endif()
  set(configure_output "${out}" PARENT_SCOPE)
endfunction()

set(hide_all "")
foreach(name ${optional})
  list(APPEND hide_all -DCMAKE_DISABLE_FIND_PACKAGE_${name}=ON)
endforeach()
configure("${WORK}/none" ${hide_all})
foreach(skipped "benchmarks skipped" "examples skipped" "tests skipped")
  string(FIND "${configure_output}" "dynroute: ${skipped}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the configure without optional packages does not say '${skipped}':\n${configure_output}")
  endif()
endforeach()
foreach(step "--build;${WORK}/none" "--install;${WORK}/none;--prefix;${WORK}/prefix")
  execute_process(COMMAND ${CMAKE_COMMAND} ${step} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cmake ${step} failed:\n${out}\n${err}")
  endif()
endforeach()
if(NOT EXISTS "${WORK}/prefix/share/cmake/dynroute/dynrouteConfig.cmake" OR
   NOT EXISTS "${WORK}/prefix/include/dynroute/dynroute.hpp")
  message(FATAL_ERROR "the install lacks the package config or the headers")
endif()
message(STATUS "all optional packages hidden: configure, build and install passed")

foreach(name ${optional})
  configure("${WORK}/without-${name}" -DCMAKE_DISABLE_FIND_PACKAGE_${name}=ON
            -DDYNROUTE_BUILD_BENCHMARKS=ON)
  message(STATUS "without ${name}: configured")
endforeach()
