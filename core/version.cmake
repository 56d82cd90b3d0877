# Writes the `git describe` of the source tree into OUT, touching it only when it changes.
# Run as `cmake -DSRC=<source dir> -DOUT=<file> -P version.cmake` (the top-level CMakeLists.txt
# passes the project's own directories, so it works under add_subdirectory too).
if(NOT DEFINED SRC OR NOT DEFINED OUT)
  message(FATAL_ERROR "version.cmake: expected -DSRC=<source dir> -DOUT=<file>")
endif()
execute_process(COMMAND git describe --always --dirty --tags
                WORKING_DIRECTORY ${SRC} OUTPUT_VARIABLE version
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR version STREQUAL "")
  set(version "unknown")
endif()
set(text "#include \"core/version.h\"\nnamespace geo {\nconst char* code_version() { return \"${version}\"; }\n}  // namespace geo\n")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
else()
  set(old "")
endif()
if(NOT old STREQUAL text)
  file(WRITE ${OUT} "${text}")
endif()
