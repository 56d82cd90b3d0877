# Builds and runs the consumer (main.cc) against the workbench, as ctest's consumer_find_package
# and consumer_add_subdirectory do (tests/CMakeLists.txt):
#   cmake -DMODE=find_package|add_subdirectory -DWORK=<dir> -DSOURCE=<workbench source>
#         -DBUILD=<workbench build> -DPREFIX_PATH=<prefixes, colon-separated> -DCXX=<compiler>
#         [-DLAUNCHER=<compiler launcher>] [-DBUILD_TYPE=Release] [-DJOBS=2] -P run.cmake
# find_package: `cmake --install BUILD --prefix WORK/prefix`, then the consumer configured with
# find_package(geodesic) against that prefix, built and run with GEODESIC_ROBOTS_DIR at the
# installed robots. add_subdirectory: the consumer configured with the source tree as a
# subdirectory, its one target built (the library is compiled again, as a unity build of eight
# sources per unit: 60% of the time, and a check that the sources build that way), and run. Any failing step
# fails the test with that step's output. The prefixes go through the environment's
# CMAKE_PREFIX_PATH, which find_package searches too (a list would not survive a command line).
foreach(var MODE WORK SOURCE CXX)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run.cmake: -D${var}=... is required")
  endif()
endforeach()
if(NOT DEFINED BUILD_TYPE OR BUILD_TYPE STREQUAL "")
  set(BUILD_TYPE Release)
endif()
if(NOT DEFINED JOBS)
  cmake_host_system_information(RESULT JOBS QUERY NUMBER_OF_LOGICAL_CORES)
endif()

function(step name)
  string(TIMESTAMP start "%s")
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  string(TIMESTAMP stop "%s")
  math(EXPR seconds "${stop} - ${start}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer (${MODE}): ${name} failed (${rc}) after ${seconds} s:\n${out}")
  endif()
  message(STATUS "consumer (${MODE}): ${name}: ${seconds} s")
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

set(consumer_build ${WORK}/build)
file(REMOVE_RECURSE ${WORK})
set(configure_args -S ${SOURCE}/tests/consumer -B ${consumer_build} -DCMAKE_BUILD_TYPE=${BUILD_TYPE}
                   -DCMAKE_CXX_COMPILER=${CXX})
if(DEFINED LAUNCHER AND NOT LAUNCHER STREQUAL "")
  list(APPEND configure_args -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()

if(MODE STREQUAL "find_package")
  if(NOT DEFINED BUILD)
    message(FATAL_ERROR "run.cmake: -DBUILD=<workbench build dir> is required for find_package")
  endif()
  set(prefix ${WORK}/prefix)
  step("install" ${CMAKE_COMMAND} --install ${BUILD} --prefix ${prefix})
  foreach(installed include/geodesic/solvers/shooting.h lib/cmake/geodesic/geodesicConfig.cmake
                    lib/cmake/geodesic/geodesicConfigVersion.cmake bin/geodesic
                    share/geodesic/robots/paper_arm.json)
    if(NOT EXISTS ${prefix}/${installed})
      message(FATAL_ERROR "consumer (find_package): the install has no ${installed}")
    endif()
  endforeach()
  step("configure" ${CMAKE_COMMAND} -E env "CMAKE_PREFIX_PATH=${prefix}:${PREFIX_PATH}"
       ${CMAKE_COMMAND} ${configure_args})
  step("build" ${CMAKE_COMMAND} --build ${consumer_build} --target consumer -j ${JOBS})
  # GEODESIC_ROBOTS_DIR is where the built-in robots are read: a folder without them fails the
  # built-in case, naming the file it could not open.
  execute_process(COMMAND ${CMAKE_COMMAND} -E env GEODESIC_ROBOTS_DIR=${WORK}/no-robots
                          ${consumer_build}/consumer
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(rc EQUAL 0 OR NOT out MATCHES "cannot open ${WORK}/no-robots/paper_arm.json")
    message(FATAL_ERROR "consumer (find_package): GEODESIC_ROBOTS_DIR=${WORK}/no-robots did not "
                        "fail on paper_arm.json (exit ${rc}):\n${out}")
  endif()
  # The installed robots, not the source tree's.
  step("run" ${CMAKE_COMMAND} -E env GEODESIC_ROBOTS_DIR=${prefix}/share/geodesic/robots
       ${consumer_build}/consumer)
  set(consumer_output "${step_output}")
  # The installed command reads the robots installed beside it (P/bin/geodesic,
  # P/share/geodesic/robots), wherever P is: without the file, it names the one it missed.
  file(WRITE ${WORK}/arm.json
       "{\"name\": \"arm\", \"robot\": {\"model\": \"paper_arm\"}, \"metric\": {\"type\": \"arc_length\"}}")
  step("installed command" ${CMAKE_COMMAND} -E env --unset=GEODESIC_ROBOTS_DIR
       ${prefix}/bin/geodesic inspect ${WORK}/arm.json -q 0.1,0.5,0.7)
  file(REMOVE ${prefix}/share/geodesic/robots/paper_arm.json)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=GEODESIC_ROBOTS_DIR
                          ${prefix}/bin/geodesic inspect ${WORK}/arm.json -q 0.1,0.5,0.7
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 2 OR NOT out MATCHES "cannot open ${prefix}/share/geodesic/robots/paper_arm.json")
    message(FATAL_ERROR "consumer (find_package): the installed geodesic did not read "
                        "${prefix}/share/geodesic/robots (exit ${rc}):\n${out}")
  endif()
  set(step_output "${consumer_output}")
elseif(MODE STREQUAL "add_subdirectory")
  step("configure" ${CMAKE_COMMAND} -E env "CMAKE_PREFIX_PATH=${PREFIX_PATH}"
       ${CMAKE_COMMAND} ${configure_args} -DGEODESIC_SOURCE_DIR=${SOURCE} -DCMAKE_UNITY_BUILD=ON
       -DCMAKE_UNITY_BUILD_BATCH_SIZE=8)
  step("build" ${CMAKE_COMMAND} --build ${consumer_build} --target consumer -j ${JOBS})
  step("run" ${consumer_build}/consumer)
else()
  message(FATAL_ERROR "run.cmake: MODE must be find_package or add_subdirectory, got ${MODE}")
endif()
message("${step_output}")
