# A tiny consumer of the workbench's library (main.cc; docs/library.md). Two ways to get it:
#   find_package:     cmake -S tests/consumer -B <dir> -DCMAKE_PREFIX_PATH="<prefix>;<cmeel prefix>"
#                     where <prefix> is where `cmake --install` put the package;
#   add_subdirectory: cmake -S tests/consumer -B <dir> -DGEODESIC_SOURCE_DIR=<workbench source>
#                     -DCMAKE_PREFIX_PATH="<cmeel prefix>"
# The tests consumer_find_package and consumer_add_subdirectory (tests/CMakeLists.txt) do both.
cmake_minimum_required(VERSION 3.22)
project(geodesic_consumer LANGUAGES CXX)

set(GEODESIC_SOURCE_DIR "" CACHE PATH "The workbench's source tree, to add_subdirectory() it")
if(GEODESIC_SOURCE_DIR)
  # EXCLUDE_FROM_ALL: only what the consumer links is built, not the command line.
  add_subdirectory(${GEODESIC_SOURCE_DIR} geodesic EXCLUDE_FROM_ALL)
else()
  find_package(geodesic 0.1 REQUIRED)
endif()

add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE geodesic::geodesic)
target_compile_options(consumer PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                        -Wno-missing-field-initializers)
