find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3.10 CONFIG REQUIRED)
if(NOT TARGET dynroute::sumo OR NOT TARGET dynroute::gzip)
  message(FATAL_ERROR "the examples need pugixml and zlib (apt-get install libpugixml-dev zlib1g-dev)")
endif()

add_executable(dynroute-ksp ksp/dynroute_ksp.cpp)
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
