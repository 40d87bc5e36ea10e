# cmake -DROOT=<source dir> -DCLANG_FORMAT=<exe> -P check_format.cmake
# Fails if any C++ file under include/, python/, examples/, bench/ or tests/ differs from
# .clang-format.
file(GLOB_RECURSE files
     "${ROOT}/include/*.hpp" "${ROOT}/examples/*.cpp" "${ROOT}/examples/*.hpp"
     "${ROOT}/bench/*.cpp" "${ROOT}/bench/*.hpp" "${ROOT}/tests/*.cpp" "${ROOT}/tests/*.hpp"
     "${ROOT}/python/*.cpp" "${ROOT}/python/*.hpp")
list(FILTER files EXCLUDE REGEX "/node_modules/")  # examples/llm's npm packages
execute_process(COMMAND ${CLANG_FORMAT} --dry-run --Werror ${files}
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "files differ from .clang-format (run clang-format -i on them):\n${err}")
endif()
list(LENGTH files n)
message(STATUS "${n} files follow .clang-format")
