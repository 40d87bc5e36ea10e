# The Python module `dynroute` (pybind11): built when Python 3 and pybind11 are found, importable
# from <build>/python for the tests, installed into the interpreter's site-packages for the
# install prefix. docs/python.md is its guide.
set(PYBIND11_FINDPYTHON ON)
find_package(Python3 3.8 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python3_FOUND OR NOT pybind11_FOUND OR NOT TARGET dynroute::sumo)
  dynroute_skip("the Python module skipped: it needs Python 3, pybind11 and pugixml "
                "(apt-get install python3-dev pybind11-dev libpugixml-dev)")
  return()
endif()

# dynroute.sumo (the navigator in the user's TraCI loop) reuses dynroute-sumo's parts in examples/:
# it needs what they need (CLI11, nlohmann_json).
find_package(CLI11 CONFIG QUIET)
find_package(nlohmann_json 3 CONFIG QUIET)
set(DYNROUTE_PYTHON_SOURCES src/module.cpp src/bind_graph.cpp src/bind_search.cpp src/bind_road.cpp
                            src/bind_traffic.cpp src/bind_travel_time.cpp)
if(TARGET CLI11::CLI11 AND TARGET nlohmann_json::nlohmann_json)
  list(APPEND DYNROUTE_PYTHON_SOURCES src/bind_sumo.cpp src/bind_decision.cpp)
  set(DYNROUTE_PYTHON_SUMO ON)
else()
  dynroute_skip("dynroute.sumo skipped: it needs CLI11 and nlohmann_json "
                "(apt-get install libcli11-dev nlohmann-json3-dev)")
endif()
pybind11_add_module(dynroute_python MODULE NO_EXTRAS ${DYNROUTE_PYTHON_SOURCES})
set_target_properties(dynroute_python PROPERTIES
  OUTPUT_NAME _dynroute
  LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/dynroute")
# One compilation unit: the bindings share the library's headers, which then compile once.
set_target_properties(dynroute_python PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
target_include_directories(dynroute_python PRIVATE src)
target_link_libraries(dynroute_python PRIVATE dynroute::dynroute dynroute::sumo)
if(TARGET dynroute::gzip)
  target_link_libraries(dynroute_python PRIVATE dynroute::gzip)
endif()
if(TARGET dynroute_dev_flags)
  target_link_libraries(dynroute_python PRIVATE dynroute_dev_flags)
endif()
target_compile_definitions(dynroute_python PRIVATE DYNROUTE_PYTHON_VERSION="${PROJECT_VERSION}")
if(DYNROUTE_PYTHON_SUMO)
  # The commit at build time, for metrics.json's provenance (as dynroute-sumo has it).
  set(_dynroute_commit_header "${CMAKE_CURRENT_BINARY_DIR}/generated/dynroute_git_commit.h")
  add_custom_target(dynroute_python_git_commit
    COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR} -DOUT=${_dynroute_commit_header}
            -P ${PROJECT_SOURCE_DIR}/cmake/git_commit.cmake
    BYPRODUCTS ${_dynroute_commit_header})
  add_dependencies(dynroute_python dynroute_python_git_commit)
  target_include_directories(dynroute_python PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/generated"
                             "${PROJECT_SOURCE_DIR}/examples")
  target_link_libraries(dynroute_python PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json)
  target_compile_definitions(dynroute_python PRIVATE DYNROUTE_PYTHON_SUMO=1)
  if(TARGET dynroute::llm)  # policy="llm", as dynroute-sumo --policy llm
    target_link_libraries(dynroute_python PRIVATE dynroute::llm)
    target_compile_definitions(dynroute_python PRIVATE DYNROUTE_SUMO_LLM=1)
  endif()
endif()

# The package's Python files beside the module in the build tree, copied at every build.
file(GLOB DYNROUTE_PYTHON_FILES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/dynroute/*.py"
     "${CMAKE_CURRENT_SOURCE_DIR}/dynroute/*.pyi" "${CMAKE_CURRENT_SOURCE_DIR}/dynroute/py.typed")
add_custom_target(dynroute_python_files ALL
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${DYNROUTE_PYTHON_FILES}
          "${CMAKE_CURRENT_BINARY_DIR}/dynroute"
  DEPENDS dynroute_python
  COMMENT "Copying the dynroute Python package into the build tree")
set(DYNROUTE_PYTHON_BUILD_DIR "${CMAKE_CURRENT_BINARY_DIR}" PARENT_SCOPE)
set(DYNROUTE_PYTHON_EXECUTABLE "${Python3_EXECUTABLE}" PARENT_SCOPE)

# Where `cmake --install` puts the package: the interpreter's platlib for the install prefix
# (on Debian, lib/python3.X/dist-packages, so /usr/local/lib/python3.X/dist-packages for
# /usr/local), relative to the prefix so that `cmake --install --prefix P` follows P; unless set.
if(NOT DEFINED DYNROUTE_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND "${Python3_EXECUTABLE}" -c
            "import os, sys, sysconfig; p = sys.argv[1]; d = sysconfig.get_path('platlib', vars={'base': p, 'platbase': p}); print(os.path.relpath(d, p) if d.startswith(p) else d)"
            "${CMAKE_INSTALL_PREFIX}"
    OUTPUT_VARIABLE _dynroute_platlib OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(DYNROUTE_PYTHON_INSTALL_DIR "${_dynroute_platlib}" CACHE PATH
      "where cmake --install puts the dynroute Python package")
endif()
if(DYNROUTE_INSTALL)
  install(TARGETS dynroute_python LIBRARY DESTINATION "${DYNROUTE_PYTHON_INSTALL_DIR}/dynroute")
  install(FILES ${DYNROUTE_PYTHON_FILES} DESTINATION "${DYNROUTE_PYTHON_INSTALL_DIR}/dynroute")
endif()
