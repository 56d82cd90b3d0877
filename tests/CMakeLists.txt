# Unit and end-to-end tests; every test asserts mathematics or the documented CLI contract.
# Every tests/test_*.cc but the two special binaries below goes into geo_tests.
file(GLOB GEO_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cc)
list(REMOVE_ITEM GEO_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_allocation.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.cc)
add_executable(geo_tests ${GEO_TEST_SOURCES})
target_link_libraries(geo_tests PRIVATE geo_core GTest::gtest GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(geo_tests)

# The hot loops do not allocate. This binary replaces the global allocator with a counting
# one, so it is kept apart from the other tests.
add_executable(geo_alloc_tests test_allocation.cc)
target_link_libraries(geo_alloc_tests PRIVATE geo_core GTest::gtest GTest::gtest_main)
gtest_discover_tests(geo_alloc_tests)

# The command line, run as a user would: exit codes, messages, files written or not.
add_executable(geo_cli_tests test_cli.cc)
target_link_libraries(geo_cli_tests PRIVATE GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(geo_cli_tests PRIVATE
  GEODESIC_BIN="$<TARGET_FILE:geodesic>" SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(geo_cli_tests geodesic)
gtest_discover_tests(geo_cli_tests)
