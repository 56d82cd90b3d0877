# Unit and end-to-end tests; every test asserts mathematics or the documented CLI contract.
# The sanitizer build (GEO_SANITIZE, docs/hardening.md) compiles the tests at -O0: in less than
# half the time of -O1, while what they exercise is mostly the library, kept at -O1.
if(GEO_SANITIZE)
  add_compile_options(-O0)
endif()
# There, the test objects and the library's both hold copies of the inline functions they call
# without inlining (Eigen's smallest helpers above all), and the linker keeps the first copy it
# meets for every caller: linked after the tests' objects, the library ran on their -O0 copies,
# three times slower. Its objects are put first (whole, before the tests' objects).
function(geo_link_library_first target)
  if(GEO_SANITIZE)
    target_link_options(${target} PRIVATE
      "SHELL:LINKER:--whole-archive $<TARGET_FILE:geo_core> LINKER:--no-whole-archive")
  endif()
endfunction()

# Every tests/test_*.cc but the three special binaries below goes into geo_tests.
file(GLOB GEO_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cc)
list(REMOVE_ITEM GEO_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_allocation.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.cc ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_batch.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_reference.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_failures.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_export.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/test_conformance.cc)
add_executable(geo_tests ${GEO_TEST_SOURCES})
target_link_libraries(geo_tests PRIVATE geo_core GTest::gtest GTest::gtest_main)
geo_link_library_first(geo_tests)
target_compile_options(geo_tests PRIVATE ${GEO_WARNINGS})
include(GoogleTest)
gtest_discover_tests(geo_tests)
# test_reference.cc reads the shipped configs next to robots/ (GEO_ROBOTS_DIR, no longer a
# definition of geo_core's): the path on that one file only, so the other compile lines hold none.
set_source_files_properties(test_reference.cc PROPERTIES
  COMPILE_DEFINITIONS "GEO_ROBOTS_DIR=\"${PROJECT_SOURCE_DIR}/robots\"")

# The counting global allocator (allocation_counter.h): program-wide, so it is linked only into
# the binaries that count, never into geo_tests.
add_library(geo_allocation_counter OBJECT allocation_counter.cc)
target_compile_options(geo_allocation_counter PRIVATE ${GEO_WARNINGS})
if(GEO_SANITIZE)
  # ASan owns malloc: no replacement allocator there (allocation_counter.cc, docs/hardening.md).
  target_compile_definitions(geo_allocation_counter PUBLIC GEO_NO_ALLOCATION_COUNTER)
endif()

# The hot loops do not allocate (not in the sanitizer build, which cannot count).
if(NOT GEO_SANITIZE)
  add_executable(geo_alloc_tests test_allocation.cc)
  target_link_libraries(geo_alloc_tests PRIVATE geo_allocation_counter geo_core GTest::gtest
    GTest::gtest_main)
  target_compile_options(geo_alloc_tests PRIVATE ${GEO_WARNINGS})
  gtest_discover_tests(geo_alloc_tests)
endif()

# The conformance suite (conformance.h): every robot × metric the product ships, one line each in
# test_conformance.cc, against the identities of metrics/metric.h. Its own binary because one of
# its properties (no allocation) needs the counting allocator.
add_executable(geo_conformance_tests conformance.cc test_conformance.cc)
target_link_libraries(geo_conformance_tests PRIVATE geo_allocation_counter geo_core GTest::gtest
  GTest::gtest_main)
geo_link_library_first(geo_conformance_tests)
target_compile_options(geo_conformance_tests PRIVATE ${GEO_WARNINGS})
gtest_discover_tests(geo_conformance_tests)

# The command line, run as a user would: exit codes, messages, files written or not.
add_executable(geo_cli_tests test_cli.cc test_cli_batch.cc test_cli_reference.cc
  test_cli_failures.cc test_cli_export.cc)
target_link_libraries(geo_cli_tests PRIVATE GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
target_include_directories(geo_cli_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(geo_cli_tests PRIVATE ${GEO_WARNINGS})
target_compile_definitions(geo_cli_tests PRIVATE
  GEODESIC_BIN="$<TARGET_FILE:geodesic>" SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(geo_cli_tests geodesic)
# The batch over MPI ranks, where mpirun is installed (OpenMPI, docs/batch.md).
if(MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  target_compile_definitions(geo_cli_tests PRIVATE GEO_TEST_MPIRUN="${MPIEXEC_EXECUTABLE}")
endif()
gtest_discover_tests(geo_cli_tests)

# The library as another project uses it (tests/consumer: the paper's arm, a shooting solve
# checked against the closed form): from the installed package (`cmake --install` into
# consumer/find_package/prefix under this build, then find_package(geodesic)), and through
# add_subdirectory (which compiles the library a second time; only the consumer is built, and
# without optimisation: build type None, no flags, and as a unity build, eight sources per unit:
# 156 s on the two-core development VM, against 250 s for None alone).
string(REPLACE ";" ":" GEO_CONSUMER_PREFIX_PATH "${CMAKE_PREFIX_PATH}")
foreach(mode find_package add_subdirectory)
  set(build_type ${CMAKE_BUILD_TYPE})
  if(mode STREQUAL "add_subdirectory")
    set(build_type None)
  endif()
  add_test(NAME consumer_${mode}
           COMMAND ${CMAKE_COMMAND} -DMODE=${mode} -DWORK=${PROJECT_BINARY_DIR}/consumer/${mode}
                   -DSOURCE=${PROJECT_SOURCE_DIR} -DBUILD=${PROJECT_BINARY_DIR}
                   -DPREFIX_PATH=${GEO_CONSUMER_PREFIX_PATH} -DCXX=${CMAKE_CXX_COMPILER}
                   -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER} -DBUILD_TYPE=${build_type}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
  # The longest tests by far (a configure and a compile): started first, so that the rest of the
  # suite runs beside them instead of after them.
  set_tests_properties(consumer_${mode} PROPERTIES LABELS consumer TIMEOUT 3000 COST 1000)
endforeach()
