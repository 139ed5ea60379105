# Fails when a C++ file of the project differs from what clang-format makes of it (.clang-format):
#   cmake -DCLANG_FORMAT=<exe> -DSOURCE_DIR=<root> -P check_format.cmake
# Every .cpp and .hpp under the modules' folders is checked, one clang-format call for all.
if(NOT CLANG_FORMAT OR NOT EXISTS "${CLANG_FORMAT}")
  message(FATAL_ERROR "format: no clang-format (Debian package clang-format, listed in packages.txt)")
endif()
set(files "")
foreach(dir engine neural ga scenes tools tests)
  file(GLOB_RECURSE found "${SOURCE_DIR}/${dir}/*.cpp" "${SOURCE_DIR}/${dir}/*.hpp")
  list(APPEND files ${found})
endforeach()
list(FILTER files EXCLUDE REGEX "/tests/fuzz/corpus/")
list(LENGTH files count)
execute_process(COMMAND "${CLANG_FORMAT}" --style=file --dry-run --Werror ${files}
                WORKING_DIRECTORY "${SOURCE_DIR}" RESULT_VARIABLE rc ERROR_VARIABLE report)
if(NOT rc EQUAL 0)
  string(REGEX MATCHALL "[^\n]*: error: [^\n]*" lines "${report}")
  list(LENGTH lines n)
  list(SUBLIST lines 0 20 first)
  list(JOIN first "\n" first)
  message(FATAL_ERROR "format: ${n} places differ from .clang-format (clang-format -i FILE fixes them); first:\n${first}")
endif()
message(STATUS "format: ${count} files as .clang-format makes them")
