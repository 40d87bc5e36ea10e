# The examples' reusable parts as named INTERFACE targets, for the tools built from them and for the
# tests and fuzz harnesses that exercise them: those link a target, never an example path.
#   dynroute_example_sumo     examples/sumo: the SUMO adapter (sumo_simulator.hpp), the driver's
#                             options and request parser, with common/ (the driver kit)
#   dynroute_example_predict  examples/predict: the replay of recorded series, the calibration
#   dynroute_example_ksp      examples/ksp: the dynroute-ksp tool's options and run
foreach(part sumo predict ksp)
  add_library(dynroute_example_${part} INTERFACE)
  target_include_directories(dynroute_example_${part} INTERFACE ${CMAKE_CURRENT_LIST_DIR})
  target_link_libraries(dynroute_example_${part} INTERFACE dynroute::dynroute)
endforeach()
