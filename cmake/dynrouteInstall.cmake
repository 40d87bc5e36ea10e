include(CMakePackageConfigHelpers)

set(DYNROUTE_CMAKE_DIR "${CMAKE_INSTALL_DATADIR}/cmake/dynroute")
set(DYNROUTE_HAS_SUMO OFF)
set(DYNROUTE_HAS_GZIP OFF)
if(TARGET dynroute_sumo)
  set(DYNROUTE_HAS_SUMO ON)
endif()
if(TARGET dynroute_gzip)
  set(DYNROUTE_HAS_GZIP ON)
endif()
set(DYNROUTE_HAS_LLM OFF)
if(TARGET dynroute_llm)
  set(DYNROUTE_HAS_LLM ON)
endif()

install(TARGETS ${DYNROUTE_EXPORTED_TARGETS} EXPORT dynrouteTargets)
install(DIRECTORY include/dynroute DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT dynrouteTargets NAMESPACE dynroute:: DESTINATION ${DYNROUTE_CMAKE_DIR})

configure_package_config_file(cmake/dynrouteConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/dynrouteConfig.cmake"
  INSTALL_DESTINATION ${DYNROUTE_CMAKE_DIR})
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/dynrouteConfigVersion.cmake"
  COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/dynrouteConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/dynrouteConfigVersion.cmake"
        DESTINATION ${DYNROUTE_CMAKE_DIR})
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/dynroute)
