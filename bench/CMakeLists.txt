find_package(benchmark CONFIG REQUIRED)
find_package(Boost 1.74 REQUIRED)

get_filename_component(_dynroute_bench_shared "${PROJECT_SOURCE_DIR}/../shared" ABSOLUTE)
set(DYNROUTE_BENCH_SHARED_DIR "${_dynroute_bench_shared}" CACHE PATH "the shared data folder (benchmarks)")

# One binary per algorithm file: bench_<name>.
function(dynroute_add_bench name)
  add_executable(bench_${name} ${name}.cpp)
  target_include_directories(bench_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(bench_${name} PRIVATE DYNROUTE_SHARED_DIR="${DYNROUTE_BENCH_SHARED_DIR}")
  target_link_libraries(bench_${name} PRIVATE dynroute::dynroute benchmark::benchmark dynroute_dev_flags ${ARGN})
endfunction()

dynroute_add_bench(dijkstra Boost::headers)

find_package(igraph CONFIG REQUIRED)
if(NOT TARGET dynroute::sumo OR NOT TARGET dynroute::gzip)
  message(FATAL_ERROR "the benchmarks need pugixml and zlib (apt-get install libpugixml-dev zlib1g-dev)")
endif()
dynroute_add_bench(ksp_exact dynroute::sumo dynroute::gzip)
dynroute_add_bench(ksp_yen dynroute::sumo dynroute::gzip)
dynroute_add_bench(ksp_igraph dynroute::sumo dynroute::gzip igraph::igraph)
dynroute_add_bench(alternatives dynroute::sumo dynroute::gzip)
dynroute_add_bench(decision dynroute::sumo dynroute::gzip)
dynroute_add_bench(navigator dynroute::sumo dynroute::gzip)
dynroute_add_bench(repeated_queries dynroute::sumo dynroute::gzip)
