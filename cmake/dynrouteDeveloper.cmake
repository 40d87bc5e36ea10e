# Settings for developing dynroute itself (never applied to consumers).
option(DYNROUTE_WERROR "Treat warnings as errors" OFF)
option(DYNROUTE_SANITIZE "Build tests, examples and benchmarks with ASan+UBSan" OFF)

add_library(dynroute_dev_flags INTERFACE)
target_compile_options(dynroute_dev_flags INTERFACE -Wall -Wextra -Wpedantic)
if(DYNROUTE_WERROR)
  target_compile_options(dynroute_dev_flags INTERFACE -Werror)
endif()
if(DYNROUTE_SANITIZE)
  # _GLIBCXX_ASSERTIONS adds bounds checks to std::vector and std::span as well.
  target_compile_options(dynroute_dev_flags INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_compile_definitions(dynroute_dev_flags INTERFACE _GLIBCXX_ASSERTIONS)
  target_link_options(dynroute_dev_flags INTERFACE -fsanitize=address,undefined)
endif()
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
