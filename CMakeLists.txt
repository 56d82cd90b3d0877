cmake_minimum_required(VERSION 3.22)
project(geodesic_workbench LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(PkgConfig REQUIRED)
# Ipopt (collocation), SUNDIALS CVODES (the cvode integrator) and ARKODE (the arkode integrator).
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(SUNDIALS 6.4 REQUIRED)
# Pinocchio (rigid-body models: URDF parser, CRBA, ABA and their derivatives) and
# example-robot-data (the Panda and UR5 descriptions) come from PyPI wheels in .venv/
# (scripts/setup.sh); their prefix is what `.venv/bin/python -m cmeel cmake` prints. When
# CMAKE_PREFIX_PATH does not name it, the project's own .venv/ is asked.
if(EXISTS ${PROJECT_SOURCE_DIR}/.venv/bin/python)
  execute_process(COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python -m cmeel cmake
                  OUTPUT_VARIABLE GEO_CMEEL_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE
                  ERROR_QUIET RESULT_VARIABLE GEO_CMEEL_RC)
  if(GEO_CMEEL_RC EQUAL 0 AND EXISTS "${GEO_CMEEL_PREFIX}")
    list(APPEND CMAKE_PREFIX_PATH "${GEO_CMEEL_PREFIX}")
  endif()
endif()
set(Boost_NO_WARN_NEW_VERSIONS ON)
set(COAL_DISABLE_HPP_FCL_WARNINGS ON)
find_package(pinocchio 3.9 REQUIRED)
find_package(example-robot-data REQUIRED)

set(GEO_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

# The code version recorded in every result file; regenerated on each build.
add_custom_target(geo_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/version.cc
          -P ${CMAKE_SOURCE_DIR}/core/version.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/version.cc)

# One file per metric, integrator, solver or robot: the sources of each part are globbed, so a
# new one needs no edit here (only its registration).
file(GLOB GEO_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/core/*.cc
  ${CMAKE_SOURCE_DIR}/robots/*.cc
  ${CMAKE_SOURCE_DIR}/metrics/*.cc
  ${CMAKE_SOURCE_DIR}/solvers/*.cc
  ${CMAKE_SOURCE_DIR}/experiments/*.cc)
list(REMOVE_ITEM GEO_SOURCES ${CMAKE_SOURCE_DIR}/experiments/main.cc
  ${CMAKE_SOURCE_DIR}/experiments/batch_mpi.cc)
add_library(geo_core STATIC ${GEO_SOURCES} ${CMAKE_BINARY_DIR}/generated/version.cc)
add_dependencies(geo_core geo_version)
target_include_directories(geo_core PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(geo_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  SUNDIALS::cvodes_shared SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared
  SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared PkgConfig::IPOPT
  pinocchio::pinocchio_default pinocchio::pinocchio_parsers example-robot-data::example-robot-data)
# Where the built-in robot descriptions (robots/*.json) are read from.
target_compile_definitions(geo_core PUBLIC GEO_ROBOTS_DIR="${PROJECT_SOURCE_DIR}/robots"
  COAL_DISABLE_HPP_FCL_WARNINGS)
target_compile_options(geo_core PRIVATE ${GEO_WARNINGS})

# `geodesic batch` under mpirun (experiments/batch_mpi.h): OpenMPI from Debian when present.
find_package(MPI COMPONENTS CXX)
add_executable(geodesic experiments/main.cc experiments/batch_mpi.cc)
target_link_libraries(geodesic PRIVATE geo_core CLI11::CLI11)
if(MPI_CXX_FOUND)
  target_link_libraries(geodesic PRIVATE MPI::MPI_CXX)
  target_compile_definitions(geodesic PRIVATE GEO_HAVE_MPI)
else()
  message(STATUS "MPI not found: geodesic batch runs in one process")
endif()
target_compile_options(geodesic PRIVATE ${GEO_WARNINGS})

# Every bench/*.cc goes into one Google Benchmark binary.
file(GLOB GEO_BENCH_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/*.cc)
add_executable(geo_bench ${GEO_BENCH_SOURCES})
target_link_libraries(geo_bench PRIVATE geo_core benchmark::benchmark)

enable_testing()
add_subdirectory(tests)
