# The install rules and the CMake package mbgen (docs/architecture.md):
#
#   cmake --install build --prefix P
#   find_package(mbgen REQUIRED)            # with CMAKE_PREFIX_PATH=P in another project
#   target_link_libraries(app PRIVATE mbgen::runtime)     # or mbgen::generator
#
# mbgen::runtime is the numeric runtime with the controllers, the EKF and the simulator (needs
# Eigen, fmt and nlohmann-json); mbgen::generator the symbolic generator and compile-and-load
# (needs GiNaC too); a full build also installs the mbgen tool (bin/mbgen, imported as
# mbgen::mbgen). A MBGEN_RUNTIME_ONLY build installs mbgen::runtime alone.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(MBGEN_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/mbgen)

set_target_properties(mbgen_runtime PROPERTIES EXPORT_NAME runtime)
install(TARGETS mbgen_runtime EXPORT mbgenRuntimeTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/runtime/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT mbgenRuntimeTargets NAMESPACE mbgen:: DESTINATION ${MBGEN_CMAKE_DIR})

set(MBGEN_INSTALLS_GENERATOR OFF)
if(TARGET mbgen_generator)
  set(MBGEN_INSTALLS_GENERATOR ON)
  set_target_properties(mbgen_generator PROPERTIES EXPORT_NAME generator)
  install(TARGETS mbgen_generator EXPORT mbgenGeneratorTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/generator/include/
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(TARGETS mbgen EXPORT mbgenGeneratorTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(EXPORT mbgenGeneratorTargets NAMESPACE mbgen:: DESTINATION ${MBGEN_CMAKE_DIR})
endif()

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/mbgenConfig.cmake.in
  ${PROJECT_BINARY_DIR}/mbgenConfig.cmake INSTALL_DESTINATION ${MBGEN_CMAKE_DIR})
# 0.x: a minor version may change the interface.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/mbgenConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/mbgenConfig.cmake ${PROJECT_BINARY_DIR}/mbgenConfigVersion.cmake
        DESTINATION ${MBGEN_CMAKE_DIR})
