cmake_minimum_required(VERSION 3.22)
# The package's version (geodesicConfigVersion.cmake); each result file records `git describe`.
project(geodesic_workbench VERSION 0.1.0 LANGUAGES CXX)

# Paths are the project's own (PROJECT_SOURCE_DIR, PROJECT_BINARY_DIR), never CMAKE_SOURCE_DIR,
# so that another project can add_subdirectory() this one (docs/library.md).
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
endif()
include(GNUInstallDirs)

# The tests and the benchmarks are built when this is the top-level project, not for a project
# that adds it as a subdirectory (whose own BUILD_TESTING does not turn ours on). Neither the
# library nor the command line needs GoogleTest or Google Benchmark.
if(PROJECT_IS_TOP_LEVEL)
  option(BUILD_TESTING "Build the tests (GoogleTest)" ON)
endif()
option(GEO_BUILD_BENCHMARKS "Build geo_bench (Google Benchmark)" ${PROJECT_IS_TOP_LEVEL})
set(GEO_BUILD_TESTS OFF)
if(PROJECT_IS_TOP_LEVEL AND BUILD_TESTING)
  set(GEO_BUILD_TESTS ON)
endif()

# Hardening (docs/hardening.md, scripts/sanitize.sh): GEO_SANITIZE builds every target with
# AddressSanitizer and UndefinedBehaviorSanitizer (any report fails the program) and libstdc++'s
# bounds assertions; GEO_FUZZ (clang) adds the libFuzzer targets of fuzz/ (see below).
option(GEO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GEO_FUZZ "Build the libFuzzer targets of fuzz/ (clang)" OFF)
if(GEO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_compile_definitions(_GLIBCXX_ASSERTIONS)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)
if(GEO_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(GEO_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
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
# Under add_subdirectory, geodesic::geodesic is linked from another directory, which must see
# every target it carries: those found here (and what they bring: hpp-fcl, Boost, ...) are
# directory-scoped unless made global.
if(NOT PROJECT_IS_TOP_LEVEL)
  get_directory_property(GEO_IMPORTED_TARGETS IMPORTED_TARGETS)
  foreach(target IN LISTS GEO_IMPORTED_TARGETS)
    set_target_properties(${target} PROPERTIES IMPORTED_GLOBAL TRUE)
  endforeach()
endif()

# On every target of the project, the tests and geo_bench included; third-party headers are
# system headers (imported targets), so these flags judge our code only. Aggregates given only
# their leading members (BvpProblem{&metric, q_start, q_goal, t}) take the default member
# initialisers of the rest by design, which -Wmissing-field-initializers (in -Wextra) flags.
set(GEO_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
                 -Wno-missing-field-initializers)

# The code version recorded in every result file; regenerated on each build.
add_custom_target(geo_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR}
          -DOUT=${PROJECT_BINARY_DIR}/generated/version.cc -P ${PROJECT_SOURCE_DIR}/core/version.cmake
  BYPRODUCTS ${PROJECT_BINARY_DIR}/generated/version.cc)

# One file per metric, integrator, solver or robot: the sources of each part are globbed, so a
# new one needs no edit here (only its registration).
file(GLOB GEO_SOURCES CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/core/*.cc
  ${PROJECT_SOURCE_DIR}/robots/*.cc
  ${PROJECT_SOURCE_DIR}/metrics/*.cc
  ${PROJECT_SOURCE_DIR}/solvers/*.cc
  ${PROJECT_SOURCE_DIR}/experiments/*.cc)
list(REMOVE_ITEM GEO_SOURCES ${PROJECT_SOURCE_DIR}/experiments/main.cc
  ${PROJECT_SOURCE_DIR}/experiments/batch_mpi.cc)
# The library: geo_core here, geodesic::geodesic for a consumer (the alias, and the name it is
# exported under). Position-independent, so that it can be linked into a shared module.
add_library(geo_core STATIC ${GEO_SOURCES} ${PROJECT_BINARY_DIR}/generated/version.cc)
add_library(geodesic::geodesic ALIAS geo_core)
set_target_properties(geo_core PROPERTIES EXPORT_NAME geodesic OUTPUT_NAME geodesic
                                          POSITION_INDEPENDENT_CODE ON)
add_dependencies(geo_core geo_version)
target_compile_features(geo_core PUBLIC cxx_std_20)
# Headers are included by their path in the tree ("solvers/shooting.h"), from the source tree
# or from include/geodesic/ of an installed prefix.
target_include_directories(geo_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/geodesic>)
target_link_libraries(geo_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  SUNDIALS::cvodes_shared SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared
  SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared PkgConfig::IPOPT
  pinocchio::pinocchio_default pinocchio::pinocchio_parsers example-robot-data::example-robot-data)
target_compile_definitions(geo_core PUBLIC COAL_DISABLE_HPP_FCL_WARNINGS)
# Where the built-in robot descriptions (robots/*.json) are looked for (robots/multibody.cc: the
# variable GEODESIC_ROBOTS_DIR, else the installed copy, else the source tree): on that one file
# only, so that no other file's compile line holds a path.
set(GEO_ROBOTS_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/geodesic/robots)
set_source_files_properties(${PROJECT_SOURCE_DIR}/robots/multibody.cc PROPERTIES
  COMPILE_DEFINITIONS "GEO_ROBOTS_INSTALL_DIR=\"${CMAKE_INSTALL_PREFIX}/${GEO_ROBOTS_INSTALL_DIR}\";GEO_ROBOTS_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}/robots\"")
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
if(GEO_BUILD_BENCHMARKS)
  file(GLOB GEO_BENCH_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/*.cc)
  add_executable(geo_bench ${GEO_BENCH_SOURCES})
  target_link_libraries(geo_bench PRIVATE geo_core benchmark::benchmark)
  target_compile_options(geo_bench PRIVATE ${GEO_WARNINGS})
endif()

# cmake --install: the headers, the library, the command, the robot descriptions and the CMake
# package geodesic (cmake/install.cmake, docs/library.md).
include(${PROJECT_SOURCE_DIR}/cmake/install.cmake)

if(GEO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# The fuzzers' regression inputs are replayed by geo_tests in every build (docs/hardening.md);
# GEO_FUZZ (clang) instruments geo_core for libFuzzer and builds the fuzz targets of fuzz/.
if(GEO_BUILD_TESTS)
  set_source_files_properties(tests/test_fuzz_regressions.cc DIRECTORY tests PROPERTIES
    COMPILE_DEFINITIONS GEO_FUZZ_DIR="${PROJECT_SOURCE_DIR}/fuzz")
endif()
if(GEO_FUZZ)
  target_compile_options(geo_core PRIVATE -fsanitize=fuzzer-no-link)
  add_subdirectory(fuzz)
endif()

# `import geodesic` (python/, docs/python.md), where pybind11 is installed.
option(GEO_BUILD_PYTHON "Build the geodesic Python module and its pytest suites" ON)
if(GEO_BUILD_PYTHON)
  add_subdirectory(python)
endif()
