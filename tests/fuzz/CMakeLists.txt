# Fuzz harnesses, one per input surface (docs/fuzzing.md). Each is built twice:
#   fuzz_replay_NAME  with any compiler, in the first test pass: ctest replays the seed corpus and
#                     the regression inputs of tests/fuzz/corpus/NAME;
#   fuzz_NAME         with Clang and -DDYNROUTE_BUILD_FUZZERS=ON: a libFuzzer binary
#                     (-fsanitize=fuzzer,address,undefined), run by tests/fuzz/run_fuzzers.sh.
option(DYNROUTE_BUILD_FUZZERS "Build the libFuzzer harnesses (needs Clang and libFuzzer)" OFF)
# The test command turns the replays off when its fuzzing step runs: that step replays every
# corpus under the sanitizers before it fuzzes.
option(DYNROUTE_FUZZ_REPLAY "Build the corpus replays fuzz_replay_NAME and their tests" ON)

set(_fuzz_net "${PROJECT_SOURCE_DIR}/tests/scripts/tiny.net.xml")

# The replay driver's main, compiled once for every harness.
set(_fuzz_replay OFF)
if(DYNROUTE_FUZZ_REPLAY AND NOT DYNROUTE_SANITIZE)
  set(_fuzz_replay ON)
endif()
if(_fuzz_replay)
  add_library(dynroute_fuzz_replay_main OBJECT replay_main.cpp)
  target_link_libraries(dynroute_fuzz_replay_main PRIVATE dynroute_dev_flags)
endif()

function(dynroute_add_fuzz_harness name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  set(common_includes ${CMAKE_CURRENT_SOURCE_DIR}/..)
  # Not in the sanitizer pass: the libFuzzer binaries run every corpus input under ASan + UBSan.
  if(_fuzz_replay)
    add_executable(fuzz_replay_${name} fuzz_${name}.cpp $<TARGET_OBJECTS:dynroute_fuzz_replay_main>)
    target_include_directories(fuzz_replay_${name} PRIVATE ${common_includes})
    target_compile_definitions(fuzz_replay_${name} PRIVATE DYNROUTE_FUZZ_NET="${_fuzz_net}")
    target_link_libraries(fuzz_replay_${name} PRIVATE dynroute::dynroute dynroute_dev_flags
                          ${F_LIBS})
    add_test(NAME fuzz_replay_${name}
             COMMAND fuzz_replay_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  endif()
  if(DYNROUTE_BUILD_FUZZERS)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_include_directories(fuzz_${name} PRIVATE ${common_includes})
    target_compile_definitions(fuzz_${name} PRIVATE DYNROUTE_FUZZ_NET="${_fuzz_net}")
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined
                           -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(fuzz_${name} PRIVATE dynroute::dynroute ${F_LIBS})
    add_dependencies(dynroute_fuzzers fuzz_${name})
  endif()
endfunction()

if(DYNROUTE_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "DYNROUTE_BUILD_FUZZERS needs Clang (CMAKE_CXX_COMPILER=clang++), not "
                        "${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_custom_target(dynroute_fuzzers)
endif()

dynroute_add_fuzz_harness(sumo_net LIBS dynroute::sumo dynroute::gzip)
dynroute_add_fuzz_harness(text_graph)
dynroute_add_fuzz_harness(sumo_routes LIBS dynroute::sumo)
dynroute_add_fuzz_harness(sumo_edgedata LIBS dynroute::sumo)
dynroute_add_fuzz_harness(llm_reply)
dynroute_add_fuzz_harness(ksp)
dynroute_add_fuzz_harness(alternatives)
find_package(CLI11 CONFIG QUIET)
find_package(nlohmann_json 3.10 CONFIG QUIET)
if(TARGET CLI11::CLI11 AND TARGET nlohmann_json::nlohmann_json)
  dynroute_add_fuzz_harness(cli LIBS dynroute::sumo dynroute::gzip CLI11::CLI11
                            nlohmann_json::nlohmann_json dynroute_example_sumo dynroute_example_ksp)
else()
  dynroute_skip("the command-line fuzz harness skipped: it needs CLI11 and "
                 "nlohmann_json (apt-get install libcli11-dev nlohmann-json3-dev)")
endif()
