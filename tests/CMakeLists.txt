find_package(doctest CONFIG QUIET)
if(NOT TARGET doctest::doctest OR NOT TARGET dynroute::sumo OR NOT TARGET dynroute::gzip)
  dynroute_skip("tests skipped: they need doctest, pugixml and zlib "
                 "(apt-get install doctest-dev libpugixml-dev zlib1g-dev)")
  return()
endif()

# Where the shared data sets are expected: ../shared beside the clone (override at configure time
# with -DDYNROUTE_SHARED_DIR=..., or at run time with the environment variable of the same name).
get_filename_component(_dynroute_default_shared "${PROJECT_SOURCE_DIR}/../shared" ABSOLUTE)
set(DYNROUTE_SHARED_DIR "${_dynroute_default_shared}" CACHE PATH "the shared data folder")

add_library(dynroute_test_main OBJECT support/doctest_main.cpp)
target_link_libraries(dynroute_test_main PUBLIC doctest::doctest)
add_library(dynroute_shared_main OBJECT support/shared_data_main.cpp)
target_link_libraries(dynroute_shared_main PUBLIC doctest::doctest)
target_compile_definitions(dynroute_shared_main PUBLIC DYNROUTE_SHARED_DIR="${DYNROUTE_SHARED_DIR}")

# dynroute_test_program(name SOURCES ... [SHARED] [LIBS ...]): a doctest program. SHARED programs
# need ../shared; they exit 77 (skipped) when it is absent, and fail under CI=true.
function(dynroute_test_program name)
  cmake_parse_arguments(T "SHARED" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(T_SHARED)
    target_link_libraries(${name} PRIVATE dynroute_shared_main)
  else()
    target_link_libraries(${name} PRIVATE dynroute_test_main)
  endif()
  target_link_libraries(${name} PRIVATE dynroute::dynroute doctest::doctest dynroute_dev_flags ${T_LIBS})
  target_compile_definitions(${name} PRIVATE DYNROUTE_TEST_SCRIPTS="${CMAKE_CURRENT_SOURCE_DIR}/scripts")
  # -O1, not Release's -O3, for the test suites: 40 % less compile time (the test command's
  # budget), the same outcomes, a few seconds more to run; the tools, benchmarks and the Python
  # module keep -O3, so the library's headers still compile warning-free where it matters.
  if(CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT DYNROUTE_SANITIZE)
    target_compile_options(${name} PRIVATE -O1)
  endif()
endfunction()

# dynroute_add_test_suite(program SOURCES ... [SHARED] [LIBS ...] [BATCH n]): the test files of one
# layer built as one program, n files to a compilation unit (a unity build: the header-only
# library's code is compiled once per unit, not once per file; each file keeps to the namespace
# named after it). Each file is still its own ctest test, named after it, which runs that file's
# test cases only (doctest's --source-file) and fails if there are none.
function(dynroute_add_test_suite program)
  cmake_parse_arguments(T "SHARED" "BATCH" "SOURCES;LIBS" ${ARGN})
  set(shared)
  if(T_SHARED)
    set(shared SHARED)
  endif()
  dynroute_test_program(${program} ${shared} SOURCES ${T_SOURCES} LIBS ${T_LIBS})
  set_target_properties(${program} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${T_BATCH})
  foreach(source ${T_SOURCES})
    get_filename_component(test ${source} NAME_WE)
    add_test(NAME ${test} COMMAND ${program} --source-file=*tests/${source})
    set_tests_properties(${test} PROPERTIES SKIP_RETURN_CODE 77
                         FAIL_REGULAR_EXPRESSION "test cases: +0 [|]")
  endforeach()
endfunction()

# The search layer: graphs, searches, landmarks, k shortest paths, the query objects.
dynroute_add_test_suite(tests_search BATCH 0 SOURCES
                        test_graph_io.cpp test_search.cpp test_ksp.cpp
                        test_time_dependent.cpp test_landmarks.cpp test_queries.cpp)

# Tests whose outcome does not depend on the build's flags (the compiler run on purpose-made files,
# CMake configures and consumer builds with their own flags, Python on text) run in the first pass;
# the sanitizer pass runs the rest.
if(NOT DYNROUTE_SANITIZE)
# Named concepts reject wrong types with a readable message (and the control compiles).
foreach(case not_a_digraph:Digraph not_arc_weights:ArcWeights not_arc_durations:ArcDurations
             not_a_policy:DecisionPolicy
             not_a_simulator:TrafficSimulator)
  string(REPLACE ":" ";" parts ${case})
  list(GET parts 0 file)
  list(GET parts 1 concept)
  set(cf_cmd ${CMAKE_CXX_COMPILER} -std=c++20 -fsyntax-only -I${PROJECT_SOURCE_DIR}/include
      -I${EIGEN3_INCLUDE_DIR}
      ${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/${file}.cpp)
  add_test(NAME compile_fail_${file}
           COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${cf_cmd}" -DEXIT=1
                   "-DSTDERR=(constraints not satisfied|required for the satisfaction).*${concept}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/expect.cmake)
  add_test(NAME compile_control_${file}
           COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${cf_cmd};-DDYNROUTE_CONTROL" -DEXIT=0
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/expect.cmake)
endforeach()

# Only a compiler, CMake and Eigen: the default configure, build and install still work, and each
# optional package can be missing (tests/scripts/configure_optional.cmake).
add_test(NAME configure_optional_packages
         COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR}
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/configure_optional -DGENERATOR=${CMAKE_GENERATOR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/configure_optional.cmake)
set_tests_properties(configure_optional_packages PROPERTIES TIMEOUT 600)

# The package as consumers use it (with the llm component where it was built).
set(_dynroute_consumer_llm OFF)
if(TARGET dynroute::llm)
  set(_dynroute_consumer_llm ON)
endif()
foreach(mode find_package add_subdirectory)
  add_test(NAME consumer_${mode}
           COMMAND ${CMAKE_COMMAND} -DMODE=${mode} -DSOURCE=${PROJECT_SOURCE_DIR} -DBUILD=${PROJECT_BINARY_DIR}
                   -DLLM=${_dynroute_consumer_llm}
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer_${mode}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
endforeach()
endif()

# cli_test(name program exit [ARGS ...] [STDOUT regex] [STDERR regex]): runs a command-line tool
# and expects its exit code and output (scripts/expect.cmake).
function(cli_test name program exit)
  cmake_parse_arguments(T "" "STDOUT;STDERR" "ARGS" ${ARGN})
  set(extra)
  if(T_STDOUT)
    list(APPEND extra "-DSTDOUT=${T_STDOUT}")
  endif()
  if(T_STDERR)
    list(APPEND extra "-DSTDERR=${T_STDERR}")
  endif()
  add_test(NAME ${name}
           COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${program};${T_ARGS}" -DEXIT=${exit} ${extra}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/expect.cmake)
endfunction()

# The command-line tool: the issue's grid query, and exit code 2 with a message for bad input.
if(TARGET dynroute-ksp)
  set(ksp $<TARGET_FILE:dynroute-ksp>)
  cli_test(ksp_grid_300 ${ksp} 0 ARGS --grid 300x300 --from 0 --to 89999 -k 1 --json
           STDOUT "\"paths\":\\[\\{\"cost\":142825,\"nodes\":\\[0,")
  cli_test(ksp_grid_300_k10 ${ksp} 0 ARGS --grid 300x300 --from 0 --to 89999 -k 10 --json
           STDOUT "142825,.*142825,.*142830,.*142830,.*142833,.*142833,.*142833,.*142833,.*142834,.*142834,")
  cli_test(ksp_yen_grid_30 ${ksp} 0 ARGS --grid 30x30 --from 0 --to 899 -k 5 --algorithm yen --json
           STDOUT "\"timed_out\":false")
  cli_test(ksp_esx_grid_30 ${ksp} 0 ARGS --grid 30x30 --from 0 --to 899 -k 3 --algorithm esx --theta 0.5 --json
           STDOUT "\"similarity\":\\[1.0,")
  cli_test(ksp_bad_algorithm ${ksp} 2 ARGS --grid 3x3 --from 0 --to 8 --algorithm dijkstra STDERR "algorithm")
  # Found by fuzzing (tests/fuzz/corpus/cli/crash_time_cap_inf): inf made a cast overflow.
  cli_test(ksp_time_cap_inf ${ksp} 2 ARGS --grid 3x3 --from 0 --to 8 --algorithm yen --time-cap-ms 1e925
           STDERR "--time-cap-ms inf: need a number of ms in \\[0, 1e12\\]")
  cli_test(ksp_k_zero ${ksp} 2 ARGS --grid 3x3 --from 0 --to 8 -k 0 STDERR "-k 0: ask for at least one path")
  cli_test(ksp_unreachable ${ksp} 0 ARGS --graph ${CMAKE_CURRENT_SOURCE_DIR}/scripts/two_islands.gr --format dimacs
           --from 1 --to 3 --json STDOUT "\"paths\":\\[\\]")
  cli_test(ksp_from_equals_to ${ksp} 0 ARGS --grid 3x3 --from 4 --to 4 -k 3 --json
           STDOUT "\"paths\":\\[\\{\"cost\":0,\"nodes\":\\[4\\]\\}\\]")
  cli_test(ksp_repeat_grid ${ksp} 0 ARGS --grid 30x30 --repeat 50 --random-pairs 7 -k 3 --algorithm esx --json
           STDOUT "\"repeat\":\\{\"max_us\":[0-9.e+-]+,\"median_us\":[0-9.e+-]+,\"p95_us\":[0-9.e+-]+,\"paths\":1[0-9][0-9],\"queries\":50,\"seed\":7\\}")
  cli_test(ksp_repeat_needs_no_from ${ksp} 2 ARGS --grid 3x3 --repeat 5 --from 1 STDERR "excludes")
  cli_test(ksp_out_of_range ${ksp} 2 ARGS --grid 3x3 --from 0 --to 9 STDERR "--to 9 is out of range \\[0, 8\\]")
  cli_test(ksp_missing_file ${ksp} 2 ARGS --graph /nonexistent.gr --format dimacs --from 1 --to 2
           STDERR "/nonexistent.gr: cannot open file")
  cli_test(ksp_bad_format ${ksp} 2 ARGS --graph x --format csv --from 1 --to 2 STDERR "format")
  cli_test(ksp_no_graph ${ksp} 2 ARGS --from 1 --to 2 STDERR "one of --graph or --grid is required")
  cli_test(ksp_sumo_unknown_edge ${ksp} 2 ARGS --graph ${CMAKE_CURRENT_SOURCE_DIR}/scripts/tiny.net.xml --format sumo
           --from E0 --to nowhere STDERR "unknown edge id 'nowhere'")
  cli_test(ksp_sumo_route ${ksp} 0 ARGS --graph ${CMAKE_CURRENT_SOURCE_DIR}/scripts/tiny.net.xml --format sumo
           --from E0 --to E1 --json STDOUT "\"edges\":\\[\"E0\",\"E1\"\\]")
endif()

# dynroute-predict: a replay of a small recorded series, and exit code 2 with a message for bad input.
if(TARGET dynroute-predict)
  set(predict $<TARGET_FILE:dynroute-predict>)
  set(tiny_net ${CMAKE_CURRENT_SOURCE_DIR}/scripts/tiny.net.xml)
  set(tiny_edgedata ${CMAKE_CURRENT_SOURCE_DIR}/scripts/tiny.edgedata.xml)
  # E0 is entered in intervals 1, 2 and 3 (h = 1) and 2, 3 (h = 2); last value at h = 1 errs by
  # |11 - 14| + |14 - 10.5| + |10.5 - 12| = 8 s over 3 pairs, the running mean by 5.1667 s
  # (tests/test_replay.cpp works out every baseline); markov's fields must be numbers.
  cli_test(predict_tiny ${predict} 0 ARGS --net ${tiny_net} --edgedata ${tiny_edgedata} --horizons 1 2 --json
               STDOUT "\"1\":{.*\"history\":{\"mae\":1.72222222[0-9]*,.*\"last\":{\"mae\":2.666666666666666[0-9]*,.*\"markov\":{\"coverage80\":[0-9.]+,\"mae\":[0-9.]+,.*\"pairs\":3},\"2\":{.*\"pairs\":2}")
  cli_test(predict_calibration_too_short ${predict} 0 ARGS --net ${tiny_net} --edgedata ${tiny_edgedata} --calibration
               STDOUT "posterior calibration: no decision could be scored")
  cli_test(predict_not_edgedata ${predict} 2 ARGS --net ${tiny_net} --edgedata ${CMAKE_CURRENT_SOURCE_DIR}/scripts/tiny.net.xml
               STDERR "not a SUMO edgeData file: the root element is <net>")
  cli_test(predict_missing_file ${predict} 2 ARGS --net ${tiny_net} --edgedata /nonexistent.xml
               STDERR "/nonexistent.xml: cannot open file")
  cli_test(predict_needs_edgedata ${predict} 2 ARGS --net ${tiny_net} STDERR "--edgedata is required")
  cli_test(predict_bad_horizon ${predict} 2 ARGS --net ${tiny_net} --edgedata ${tiny_edgedata} --horizons 0
               STDERR "horizons")
endif()

# dynroute-queue-sim: two cars on the tiny net (10 s + 5 s each, one lane: 2 s apart at most);
# and a navigated run on it: one route only, so nothing to decide, and both still arrive.
if(TARGET dynroute-queue-sim)
  set(tiny_net ${CMAKE_CURRENT_SOURCE_DIR}/scripts/tiny.net.xml)
  set(queue_sim $<TARGET_FILE:dynroute-queue-sim>)
  set(tiny_routes ${CMAKE_CURRENT_SOURCE_DIR}/scripts/tiny.rou.xml)
  cli_test(queue_sim_tiny ${queue_sim} 0
           ARGS --net ${tiny_net} --routes ${tiny_routes} --policy none
           STDOUT "all +2 +2 +15.0 +0.0 +0 +0")
  cli_test(queue_sim_tiny_bayes ${queue_sim} 0
           ARGS --net ${tiny_net} --routes ${tiny_routes} --policy bayes --penetration 1
           STDOUT "controlled +2 +2 +15.0.*decisions 0")
  # Needs ../shared (Grid 4x4): skipped, saying so, without it; failed under CI=true.
  add_test(NAME queue_sim_outputs
           COMMAND ${CMAKE_COMMAND} -DSIM=$<TARGET_FILE:dynroute-queue-sim>
                   -DNET=${DYNROUTE_SHARED_DIR}/data/resco/grid4x4/grid4x4.net.xml
                   -DROUTES=${DYNROUTE_SHARED_DIR}/data/resco/grid4x4/grid4x4_1.rou.xml
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/queue_sim_outputs
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/queue_sim_outputs.cmake)
  set_tests_properties(queue_sim_outputs PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:")
  cli_test(queue_sim_not_routes ${queue_sim} 2
           ARGS --net ${tiny_net} --routes ${CMAKE_CURRENT_SOURCE_DIR}/scripts/tiny.edgedata.xml
           STDERR "not a SUMO route file")
endif()

# examples/sumo/reproduce.py's room-for-routing table on hand-made runs (Python alone, no SUMO).
find_package(Python3 COMPONENTS Interpreter QUIET)
if(DYNROUTE_SANITIZE)
  # (the first pass runs these Python checks)
elseif(NOT Python3_Interpreter_FOUND)
  dynroute_skip("reproduce_report skipped: it needs python3")
else()
  # The README's quoted figures are the generated pages' (tests/scripts/check_quotes.py).
  add_test(NAME readme_quotes
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_quotes.py
                   ${PROJECT_SOURCE_DIR} README.md)
  cli_test(readme_quotes_catches_a_changed_figure ${Python3_EXECUTABLE} 1
           ARGS ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_quotes.py ${PROJECT_SOURCE_DIR}
                tests/scripts/quotes/page.md
           STDOUT "page.md:7: not in tests/scripts/quotes/source.md: \\| b \\| 2.5 \\|.*4 quoted rows checked, 1 problems")
  cli_test(readme_quotes_catches_an_unstamped_source_and_an_open_quote ${Python3_EXECUTABLE} 1
           ARGS ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_quotes.py ${PROJECT_SOURCE_DIR}
                tests/scripts/quotes/broken.md
           STDOUT "broken.md:4: tests/scripts/quotes/unstamped.md does not say which commit.*broken.md:10: the quote of tests/scripts/quotes/source.md has no")
  add_test(NAME reproduce_report
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/reproduce_report.py
                   ${PROJECT_SOURCE_DIR}/examples/sumo/reproduce.py
                   ${CMAKE_CURRENT_BINARY_DIR}/reproduce_report)
  # The soak run's verdict (examples/sumo/soak.py) on hand-made samples.
  add_test(NAME soak_verdict
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/soak_verdict_test.py
                   ${PROJECT_SOURCE_DIR}/examples/sumo/soak.py)
  # dynroute-sumo compare --map's edge map (examples/sumo/edge_map.py) on hand-made runs.
  add_test(NAME edge_map
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/edge_map_test.py
                   ${PROJECT_SOURCE_DIR}/examples/sumo/edge_map.py
                   ${CMAKE_CURRENT_BINARY_DIR}/edge_map)
endif()

# dynroute-sumo in SUMO (libsumo and libtraci): tests/scripts/sumo_driver.py says what it checks.
if(TARGET dynroute-sumo AND NOT Python3_Interpreter_FOUND)
  dynroute_skip("the SUMO driver's tests skipped: they need python3")
elseif(TARGET dynroute-sumo)
  # The soak run (examples/sumo/soak.py): Ingolstadt21's hour with the controller on, memory not
  # growing (latency is judged where soak.py writes docs/results.md, on an otherwise idle
  # machine). Not under the sanitizers: their quarantine grows the heap.
  if(NOT DYNROUTE_SANITIZE)
    add_test(NAME soak_ingolstadt21
             COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/sumo/soak.py
                     ${DYNROUTE_SHARED_DIR}/data --sim $<TARGET_FILE:dynroute-sumo>
                     --out ${CMAKE_CURRENT_BINARY_DIR}/soak --memory-only)
    set_tests_properties(soak_ingolstadt21 PROPERTIES ENVIRONMENT "SUMO_HOME=/usr/share/sumo"
                         SKIP_RETURN_CODE 77 TIMEOUT 600)
  endif()
  set(_driver_pass "")
  if(DYNROUTE_SANITIZE)
    set(_driver_pass --sanitized)  # the runs that only repeat the first pass's are left out
  endif()
  add_test(NAME sumo_driver
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/sumo_driver.py
                   $<TARGET_FILE:dynroute-sumo> ${CMAKE_CURRENT_BINARY_DIR}/sumo_driver
                   ${DYNROUTE_SHARED_DIR} ${_driver_pass})
  # SUMO's own library leaks at exit; that is not ours to fix, and not hidden for our code.
  # Without ../shared the Grid 4x4 part prints SKIPPED (the Manhattan part still runs): ctest
  # then lists the test as skipped, not passed.
  set_tests_properties(sumo_driver PROPERTIES
    ENVIRONMENT "SUMO_HOME=/usr/share/sumo;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/scripts/lsan_sumo.supp"
    SKIP_REGULAR_EXPRESSION "SKIPPED:" TIMEOUT 600)
  # Scenarios in each of SUMO's styles, every mode to the end (tests/scripts/sumo_scenarios.py).
  add_test(NAME sumo_scenarios
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/sumo_scenarios.py
                   $<TARGET_FILE:dynroute-sumo> ${CMAKE_CURRENT_BINARY_DIR}/sumo_scenarios)
  set_tests_properties(sumo_scenarios PROPERTIES
    ENVIRONMENT "SUMO_HOME=/usr/share/sumo;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/scripts/lsan_sumo.supp"
    TIMEOUT 600)
  # The stress corpus's verdicts on hand-made runs, and one small case of it in SUMO.
  add_test(NAME stress_report
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/stress_report.py
                   ${PROJECT_SOURCE_DIR}/examples/sumo/stress.py $<TARGET_FILE:dynroute-sumo>
                   ${CMAKE_CURRENT_BINARY_DIR}/stress_report ${DYNROUTE_SHARED_DIR})
  set_tests_properties(stress_report PROPERTIES
    ENVIRONMENT "SUMO_HOME=/usr/share/sumo;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/scripts/lsan_sumo.supp"
    SKIP_REGULAR_EXPRESSION "SKIPPED:" TIMEOUT 600)
  # The LLM policy against a real local model (examples/llm/serve): tests/scripts/llm_server.py.
  # Not in the sanitizer pass: its C++ side (policy, HTTP backend, faults) runs there in test_llm
  # and test_llm_http, and the model's few minutes of answers would only be repeated.
  if(TARGET dynroute::llm AND NOT DYNROUTE_SANITIZE)
    add_test(NAME llm_server
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/llm_server.py
                     $<TARGET_FILE:dynroute-sumo> ${PROJECT_SOURCE_DIR}/examples/llm/serve
                     ${CMAKE_CURRENT_BINARY_DIR}/llm_server ${DYNROUTE_SHARED_DIR})
    set_tests_properties(llm_server PROPERTIES
      ENVIRONMENT "SUMO_HOME=/usr/share/sumo;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/scripts/lsan_sumo.supp"
      SKIP_RETURN_CODE 77 TIMEOUT 900 COST 1000)  # the longest: ctest -j starts it first
  endif()
  cli_test(sumo_missing_cfg $<TARGET_FILE:dynroute-sumo> 2
           ARGS --sumocfg ${CMAKE_CURRENT_BINARY_DIR}/no-such.sumocfg STDERR "no-such.sumocfg")
  cli_test(sumo_no_scenario $<TARGET_FILE:dynroute-sumo> 2 ARGS --policy bayes
           STDERR "--sumocfg or --scenario")
endif()

# The house's size limits (tests/scripts/check_sizes.py): headers, the navigator loop, functions.
find_program(DYNROUTE_CTAGS NAMES ctags-universal universal-ctags ctags)
if(DYNROUTE_SANITIZE)
  # (checked in the first pass)
elseif(DYNROUTE_CTAGS AND Python3_Interpreter_FOUND)
  add_test(NAME size_limits
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_sizes.py
                   ${PROJECT_SOURCE_DIR} ${DYNROUTE_CTAGS})
  cli_test(size_limits_catches_a_long_function ${Python3_EXECUTABLE} 1
           ARGS ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_sizes.py
                ${CMAKE_CURRENT_SOURCE_DIR}/scripts/sizes ${DYNROUTE_CTAGS} 1
           STDOUT "long.hpp:4: sixty_one_lines has 61 lines \\(the limit is 60\\)\ncheck_sizes: 3 functions")
else()
  dynroute_skip("size_limits test skipped: it needs python3 and universal-ctags "
                "(apt-get install universal-ctags)")
endif()

# The house format (.clang-format) is enforced, not just shipped.
find_program(DYNROUTE_CLANG_FORMAT NAMES clang-format clang-format-14)
if(DYNROUTE_SANITIZE)
  # (checked in the first pass)
elseif(NOT DYNROUTE_CLANG_FORMAT)
  dynroute_skip("the format test skipped: it needs clang-format (apt-get install clang-format)")
else()
  add_test(NAME format COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
                                 -DCLANG_FORMAT=${DYNROUTE_CLANG_FORMAT}
                                 -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_format.cmake)
endif()
# Its own program: it replaces the global operator new (which would hide every other file's
# allocations from AddressSanitizer). In the first pass only: what it counts does not depend on
# the flags, and the query objects it runs run under the sanitizers in test_queries.
if(NOT DYNROUTE_SANITIZE)
  dynroute_test_program(test_allocations SOURCES test_allocations.cpp)
  add_test(NAME test_allocations COMMAND test_allocations)
endif()

# io/file.hpp built with and without zlib in one program (the one-definition rule).
if(TARGET dynroute::gzip)
  add_executable(test_read_file_odr odr/main.cpp odr/with_zlib.cpp)
  set_source_files_properties(odr/with_zlib.cpp PROPERTIES COMPILE_DEFINITIONS DYNROUTE_WITH_ZLIB)
  find_package(ZLIB REQUIRED)
  target_link_libraries(test_read_file_odr PRIVATE dynroute::dynroute doctest::doctest ZLIB::ZLIB
                        dynroute_dev_flags)
  # Calls go through the symbols, as in a debug build, so a merged definition would show.
  target_compile_options(test_read_file_odr PRIVATE -fno-inline)
  add_test(NAME test_read_file_odr COMMAND test_read_file_odr)
endif()

# The decision layer, the navigator's parts and the coordinator (the LLM client's HTTP test where
# the llm component was built).
set(_dynroute_decision_tests test_decision.cpp test_llm.cpp test_coordination.cpp)
set(_dynroute_decision_libs dynroute::sumo)
if(TARGET dynroute::llm)
  list(APPEND _dynroute_decision_tests test_llm_http.cpp)
  list(APPEND _dynroute_decision_libs dynroute::llm)
else()
  dynroute_skip("test_llm_http and llm_server skipped: the llm component needs cpp-httplib and "
                "nlohmann_json (apt-get install libcpp-httplib-dev nlohmann-json3-dev)")
endif()
list(APPEND _dynroute_decision_tests
     parts/test_turn_queues.cpp parts/test_route_timing.cpp parts/test_traffic_state.cpp
     parts/test_vehicle_tracker.cpp parts/test_candidate_builder.cpp parts/test_coordinator.cpp
     parts/test_rationale.cpp parts/test_decision_outcomes.cpp)
dynroute_add_test_suite(tests_decision BATCH 0 SOURCES ${_dynroute_decision_tests}
                        LIBS ${_dynroute_decision_libs})
# Readers, replays, the queue simulator, the SUMO adapter and bad input everywhere.
dynroute_add_test_suite(tests_io BATCH 0 SOURCES
                        test_sumo_parse.cpp test_replay.cpp test_queue_sim.cpp
                        test_bad_input.cpp test_sumo_adapter.cpp
                        LIBS dynroute::sumo dynroute::gzip dynroute_example_predict dynroute_example_sumo)
# Everything that reads ../shared: the real networks, their decisions and predictions, the navigator.
dynroute_add_test_suite(tests_shared SHARED BATCH 0 SOURCES
                        test_sumo_nets.cpp test_roadgraphs.cpp test_queue_sim_nets.cpp
                        test_decision_nets.cpp test_prediction.cpp test_navigator.cpp
                        LIBS dynroute::sumo dynroute::gzip dynroute_example_predict)
add_subdirectory(fuzz)

# The Python module's tests (pytest, tests/python), against the module in the build tree. They
# read ../shared where the C++ tests do, and skip (fail under CI=true) the same way.
if(DEFINED DYNROUTE_PYTHON_BUILD_DIR)
  execute_process(COMMAND "${DYNROUTE_PYTHON_EXECUTABLE}" -c "import numpy, pytest, sumolib"
                  RESULT_VARIABLE _dynroute_pytest_ready OUTPUT_QUIET ERROR_QUIET)
  if(_dynroute_pytest_ready EQUAL 0)
    add_test(NAME python_pytest
             COMMAND "${DYNROUTE_PYTHON_EXECUTABLE}" -m pytest -q -p no:cacheprovider
                     "${CMAKE_CURRENT_SOURCE_DIR}/python")
    set(_dynroute_pytest_env "PYTHONPATH=${DYNROUTE_PYTHON_BUILD_DIR}"
        "DYNROUTE_SHARED_DIR=${DYNROUTE_SHARED_DIR}" "SUMO_HOME=/usr/share/sumo"
        "DYNROUTE_BUILD_DIR=${CMAKE_BINARY_DIR}")
    if(TARGET dynroute-sumo)  # the tool the navigator's Python loop is compared with
      list(APPEND _dynroute_pytest_env "DYNROUTE_SUMO_TOOL=$<TARGET_FILE:dynroute-sumo>")
    endif()
    set_tests_properties(python_pytest PROPERTIES ENVIRONMENT "${_dynroute_pytest_env}")
  else()
    dynroute_skip("the Python tests skipped: ${DYNROUTE_PYTHON_EXECUTABLE} lacks numpy, pytest or "
                  "sumolib (apt-get install python3-numpy python3-pytest sumo-tools)")
  endif()
endif()
