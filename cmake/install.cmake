# `cmake --install <build> --prefix P` (docs/library.md):
#   P/include/geodesic/{core,robots,metrics,solvers,experiments}/*.h  the headers, by tree path
#   P/lib/libgeodesic.a                                               the library
#   P/bin/geodesic                                                    the command line
#   P/share/geodesic/robots/*.json                                    the built-in robots
#   P/lib/cmake/geodesic/geodesic{Config,ConfigVersion,Targets}.cmake the package: find_package(
#                                                                     geodesic) gives the target
#                                                                     geodesic::geodesic
include(CMakePackageConfigHelpers)

set(GEO_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/geodesic)

install(TARGETS geo_core EXPORT geodesicTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# The installed command keeps the run paths to the shared libraries it links, which the install
# would otherwise strip: those of the linker's search path, and Pinocchio's folder (in the cmeel
# prefix, which may lie under the project's .venv/, where USE_LINK_PATH does not look).
get_target_property(GEO_PINOCCHIO_LIBRARY pinocchio::pinocchio_parsers LOCATION)
get_filename_component(GEO_PINOCCHIO_LIBDIR "${GEO_PINOCCHIO_LIBRARY}" DIRECTORY)
set_target_properties(geodesic PROPERTIES INSTALL_RPATH "${GEO_PINOCCHIO_LIBDIR}"
                                          INSTALL_RPATH_USE_LINK_PATH TRUE)
install(TARGETS geodesic RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(part core robots metrics solvers experiments)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${part}/
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/geodesic/${part}
          FILES_MATCHING PATTERN "*.h" PATTERN "configs" EXCLUDE)
endforeach()
file(GLOB GEO_ROBOT_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/robots/*.json)
install(FILES ${GEO_ROBOT_FILES} DESTINATION ${GEO_ROBOTS_INSTALL_DIR})

install(EXPORT geodesicTargets NAMESPACE geodesic:: DESTINATION ${GEO_CMAKE_INSTALL_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/geodesicConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/geodesicConfig.cmake
                              INSTALL_DESTINATION ${GEO_CMAKE_INSTALL_DIR})
# 0.x: a minor version may change the interface.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/geodesicConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/geodesicConfig.cmake
              ${PROJECT_BINARY_DIR}/geodesicConfigVersion.cmake
        DESTINATION ${GEO_CMAKE_INSTALL_DIR})
