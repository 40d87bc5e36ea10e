# A separate project that vendors dynroute's source tree with add_subdirectory.
cmake_minimum_required(VERSION 3.20)
project(dynroute_consumer_add_subdirectory LANGUAGES CXX)
add_subdirectory(${DYNROUTE_SOURCE_DIR} dynroute)
add_executable(consumer ../main.cpp)
target_link_libraries(consumer PRIVATE dynroute::dynroute dynroute::sumo dynroute::gzip)
