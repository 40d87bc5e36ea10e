find_package(CLI11 CONFIG QUIET)
find_package(nlohmann_json 3.10 CONFIG QUIET)
if(NOT TARGET CLI11::CLI11 OR NOT TARGET nlohmann_json::nlohmann_json OR NOT TARGET dynroute::sumo
   OR NOT TARGET dynroute::gzip)
  dynroute_skip("examples skipped: they need CLI11, nlohmann_json, pugixml and zlib "
                 "(apt-get install libcli11-dev nlohmann-json3-dev libpugixml-dev zlib1g-dev)")
  return()
endif()

# Under the sanitizers (the test command's second pass) these three are not built: their tests
# run in the first pass, and under the sanitizers their library code runs in the unit tests
# (test_ksp, test_prediction, test_replay, test_queue_sim) and dynroute-ksp's command line in the
# fuzzers (tests/fuzz). That saves 3 of the pass's 17 CPU minutes of compiling.
if(NOT DYNROUTE_SANITIZE)
  add_executable(dynroute-ksp ksp/dynroute_ksp.cpp)
  target_include_directories(dynroute-ksp PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(dynroute-ksp PRIVATE dynroute::dynroute dynroute::sumo dynroute::gzip
                        CLI11::CLI11 nlohmann_json::nlohmann_json dynroute_dev_flags)

  add_executable(dynroute-predict predict/dynroute_predict.cpp)
  target_include_directories(dynroute-predict PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(dynroute-predict PRIVATE dynroute::dynroute dynroute::sumo dynroute::gzip
                        CLI11::CLI11 nlohmann_json::nlohmann_json dynroute_dev_flags)

  add_executable(dynroute-queue-sim queue_sim/dynroute_queue_sim.cpp)
  target_include_directories(dynroute-queue-sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(dynroute-queue-sim PRIVATE dynroute::dynroute dynroute::sumo dynroute::gzip
                        CLI11::CLI11 nlohmann_json::nlohmann_json dynroute_dev_flags)
endif()

# dynroute-sumo: the navigator in SUMO through libsumo (in-process) or libtraci (TCP). SUMO ships
# no CMake config: its headers and libraries are looked for by name (Debian: apt-get install sumo).
find_path(SUMO_INCLUDE_DIR libsumo/libsumo.h)
find_library(SUMO_LIBSUMO sumocpp)
find_library(SUMO_LIBTRACI tracicpp)
if(SUMO_INCLUDE_DIR AND SUMO_LIBSUMO AND SUMO_LIBTRACI)
  add_executable(dynroute-sumo sumo/dynroute_sumo.cpp sumo/backend_libsumo.cpp
                 sumo/backend_libtraci.cpp)
  # libsumo's and libtraci's headers cannot meet in one unit; the tool's main goes with libsumo,
  # so the library's headers compile twice, not three times.
  set_target_properties(dynroute-sumo PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
  set_source_files_properties(sumo/dynroute_sumo.cpp sumo/backend_libsumo.cpp
                              PROPERTIES UNITY_GROUP libsumo)
  set_source_files_properties(sumo/backend_libtraci.cpp PROPERTIES UNITY_GROUP libtraci)
  target_include_directories(dynroute-sumo PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_include_directories(dynroute-sumo SYSTEM PRIVATE ${SUMO_INCLUDE_DIR})
  # The commit at build time, for metrics.json's provenance (cmake/git_commit.cmake).
  set(commit_header ${CMAKE_CURRENT_BINARY_DIR}/generated/dynroute_git_commit.h)
  add_custom_target(dynroute_git_commit
    COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR} -DOUT=${commit_header}
            -P ${PROJECT_SOURCE_DIR}/cmake/git_commit.cmake
    BYPRODUCTS ${commit_header})
  add_dependencies(dynroute-sumo dynroute_git_commit)
  target_include_directories(dynroute-sumo PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
  target_compile_definitions(dynroute-sumo PRIVATE
    DYNROUTE_SUMO_CHART_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/sumo/chart.py"
    DYNROUTE_SUMO_MAP_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/sumo/edge_map.py")
  target_link_libraries(dynroute-sumo PRIVATE dynroute::dynroute dynroute::sumo dynroute::gzip
                        ${SUMO_LIBSUMO} ${SUMO_LIBTRACI} CLI11::CLI11 nlohmann_json::nlohmann_json
                        dynroute_dev_flags)
  if(TARGET dynroute::llm)  # --policy llm
    target_link_libraries(dynroute-sumo PRIVATE dynroute::llm)
    target_compile_definitions(dynroute-sumo PRIVATE DYNROUTE_SUMO_LLM=1)
  endif()
  set(DYNROUTE_HAS_SUMO_DRIVER ON PARENT_SCOPE)
else()
  dynroute_skip("dynroute-sumo skipped: SUMO's libsumo/libtraci not found (apt-get install sumo)")
endif()
