# A separate project that uses an *installed* dynroute.
cmake_minimum_required(VERSION 3.20)
project(dynroute_consumer_find_package LANGUAGES CXX)
find_package(dynroute 0.1 CONFIG REQUIRED COMPONENTS sumo gzip)
add_executable(consumer ../main.cpp)
target_link_libraries(consumer PRIVATE dynroute::dynroute dynroute::sumo dynroute::gzip)
