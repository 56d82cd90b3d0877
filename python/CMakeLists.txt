# `import geodesic` (docs/python.md): the library as a Python extension module, on Debian's
# pybind11 (pybind11-dev) and Debian's interpreter, whose NumPy and pytest the tests use.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG)
if(NOT pybind11_FOUND)
  message(STATUS "pybind11 not found: no Python module (install pybind11-dev)")
  return()
endif()

# Target geodesic_python, file geodesic.<abi>.so (the executable is already called geodesic).
pybind11_add_module(geodesic_python geodesic_module.cc)
set_target_properties(geodesic_python PROPERTIES OUTPUT_NAME geodesic
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# geo_core is built position independent (the top-level CMakeLists.txt) for this shared object.
target_link_libraries(geodesic_python PRIVATE geo_core)
target_compile_options(geodesic_python PRIVATE ${GEO_WARNINGS})

# The pytest suites (python/tests/test_*.py), one ctest each, with the module on PYTHONPATH.
if(NOT GEO_BUILD_TESTS)
  return()
endif()
file(GLOB GEO_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
foreach(test_file ${GEO_PY_TESTS})
  get_filename_component(test_name ${test_file} NAME_WE)
  add_test(NAME python.${test_name}
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file})
  set_tests_properties(python.${test_name} PROPERTIES ENVIRONMENT
    "PYTHONPATH=$<TARGET_FILE_DIR:geodesic_python>;GEO_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
endforeach()
