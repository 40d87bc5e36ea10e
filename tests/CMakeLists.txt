find_package(doctest CONFIG REQUIRED)

# Where the shared data sets are expected: ../shared beside the clone (override at configure time
# with -DDYNROUTE_SHARED_DIR=..., or at run time with the environment variable of the same name).
get_filename_component(_dynroute_default_shared "${PROJECT_SOURCE_DIR}/../shared" ABSOLUTE)
set(DYNROUTE_SHARED_DIR "${_dynroute_default_shared}" CACHE PATH "the shared data folder")

add_library(dynroute_test_main OBJECT support/doctest_main.cpp)
target_link_libraries(dynroute_test_main PUBLIC doctest::doctest)
add_library(dynroute_shared_main OBJECT support/shared_data_main.cpp)
target_link_libraries(dynroute_shared_main PUBLIC doctest::doctest)
target_compile_definitions(dynroute_shared_main PUBLIC DYNROUTE_SHARED_DIR="${DYNROUTE_SHARED_DIR}")

# dynroute_add_test(name SOURCES ... [SHARED] [LIBS ...]): SHARED tests need ../shared; they are
# skipped (exit 77) when it is absent, and fail under CI=true.
function(dynroute_add_test name)
  cmake_parse_arguments(T "SHARED" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(T_SHARED)
    target_link_libraries(${name} PRIVATE dynroute_shared_main)
  else()
    target_link_libraries(${name} PRIVATE dynroute_test_main)
  endif()
  target_link_libraries(${name} PRIVATE dynroute::dynroute doctest::doctest dynroute_dev_flags ${T_LIBS})
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
endfunction()

dynroute_add_test(test_graph_io SOURCES test_graph_io.cpp)
dynroute_add_test(test_search SOURCES test_search.cpp)
dynroute_add_test(test_sumo_parse SOURCES test_sumo_parse.cpp LIBS dynroute::sumo)
dynroute_add_test(test_sumo_nets SHARED SOURCES test_sumo_nets.cpp LIBS dynroute::sumo dynroute::gzip)
target_compile_definitions(test_sumo_nets PRIVATE DYNROUTE_TEST_SCRIPTS="${CMAKE_CURRENT_SOURCE_DIR}/scripts")
dynroute_add_test(test_roadgraphs SHARED SOURCES test_roadgraphs.cpp)
