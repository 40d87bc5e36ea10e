# The library targets. Core: standard library (with threads, for the navigator's batches) + Eigen. Optional components pull their own dependency.
find_package(Eigen3 3.4 CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_package(pugixml CONFIG QUIET)
find_package(ZLIB QUIET)

add_library(dynroute INTERFACE)
add_library(dynroute::dynroute ALIAS dynroute)
target_compile_features(dynroute INTERFACE cxx_std_20)
target_include_directories(dynroute INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(dynroute INTERFACE Eigen3::Eigen Threads::Threads)
set(DYNROUTE_EXPORTED_TARGETS dynroute)

# <dynroute/io/sumo_net.hpp>: the SUMO .net.xml reader.
if(TARGET pugixml::pugixml)
  add_library(dynroute_sumo INTERFACE)
  add_library(dynroute::sumo ALIAS dynroute_sumo)
  set_target_properties(dynroute_sumo PROPERTIES EXPORT_NAME sumo)
  target_link_libraries(dynroute_sumo INTERFACE dynroute pugixml::pugixml)
  list(APPEND DYNROUTE_EXPORTED_TARGETS dynroute_sumo)
endif()

# gzip input for every reader (.net.xml.gz, .gr.gz): defines DYNROUTE_WITH_ZLIB.
if(TARGET ZLIB::ZLIB)
  add_library(dynroute_gzip INTERFACE)
  add_library(dynroute::gzip ALIAS dynroute_gzip)
  set_target_properties(dynroute_gzip PROPERTIES EXPORT_NAME gzip)
  target_link_libraries(dynroute_gzip INTERFACE dynroute ZLIB::ZLIB)
  target_compile_definitions(dynroute_gzip INTERFACE DYNROUTE_WITH_ZLIB=1)
  list(APPEND DYNROUTE_EXPORTED_TARGETS dynroute_gzip)
endif()

# <dynroute/llm/openai_backend.hpp>: the OpenAI-compatible HTTP backend of the LLM policy
# (cpp-httplib, which ships only a pkg-config file, and nlohmann_json).
find_package(nlohmann_json 3 CONFIG QUIET)
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(CPP_HTTPLIB QUIET IMPORTED_TARGET cpp-httplib)
endif()
if(TARGET nlohmann_json::nlohmann_json AND TARGET PkgConfig::CPP_HTTPLIB)
  add_library(dynroute_llm INTERFACE)
  add_library(dynroute::llm ALIAS dynroute_llm)
  set_target_properties(dynroute_llm PROPERTIES EXPORT_NAME llm)
  target_link_libraries(dynroute_llm INTERFACE dynroute nlohmann_json::nlohmann_json
                        PkgConfig::CPP_HTTPLIB)
  list(APPEND DYNROUTE_EXPORTED_TARGETS dynroute_llm)
endif()
