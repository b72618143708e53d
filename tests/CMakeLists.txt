# Every tests/test_*.cpp is one GoogleTest executable; tests/support/*.cpp is shared among them.
#
# Every test has one ctest label (ctest -L LABEL), set by labels.cmake.in:
#   unit       in-process and quick: ctest -L unit (build them: the target unit-tests)
#   generated  compiles generated code, or regenerates generated/
#   firmware   writes firmware folders and builds and runs their host build
#   qemu       cross-builds for the Cortex-M4F and runs on QEMU
#   install    installs mbgen and builds examples/consumer against it
find_package(GTest REQUIRED)
find_package(orocos_kdl REQUIRED)
include(GoogleTest)

file(GLOB MBGEN_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(mbgen_test_support STATIC ${MBGEN_TEST_SUPPORT})
target_include_directories(mbgen_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                           ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(mbgen_test_support PUBLIC mbgen_runtime mbgen_profile GTest::gtest
                      ${orocos_kdl_LIBRARIES}
                      PRIVATE mbgen_warnings)
target_compile_definitions(mbgen_test_support PUBLIC MBGEN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The second engines of the export and plant tests are optional: MuJoCo (test_*mujoco*) and
# DART with its URDF reader (test_*dart*); without them those tests are not built.
find_package(DART 6 QUIET COMPONENTS utils-urdf)

file(GLOB MBGEN_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(test_source ${MBGEN_TESTS})
  get_filename_component(test_name ${test_source} NAME_WE)
  if(test_name MATCHES "mujoco" AND NOT TARGET mbgen_plant_mujoco)
    message(STATUS "MuJoCo not found: ${test_name} is not built")
    continue()
  endif()
  if(test_name MATCHES "dart" AND NOT DART_FOUND)
    message(STATUS "DART (libdart-dev, libdart-utils-urdf-dev) not found: ${test_name} is not built")
    continue()
  endif()
  if(test_name STREQUAL "test_install" AND NOT MBGEN_INSTALL)
    continue()   # nothing to install
  endif()
  list(APPEND MBGEN_TEST_EXECUTABLES ${test_name})
  add_executable(${test_name} ${test_source})
  if(test_name MATCHES "mujoco")
    target_link_libraries(${test_name} PRIVATE mbgen_plant_mujoco)
  endif()
  if(test_name MATCHES "dart")
    target_link_libraries(${test_name} PRIVATE dart dart-utils-urdf)
  endif()
  target_link_libraries(${test_name} PRIVATE mbgen_test_support mbgen_profile GTest::gtest_main
                        fmt::fmt mbgen_warnings)
  target_compile_definitions(${test_name} PRIVATE
    MBGEN_EXE="$<TARGET_FILE:mbgen>"
    MBGEN_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  add_dependencies(${test_name} mbgen)
  if(test_name STREQUAL "test_ekf_blackfin")
    # Its second translation unit builds the control headers for the Blackfin DSP library.
    target_sources(${test_name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/blackfin/ekf_run_blackfin.cpp)
    target_link_libraries(${test_name} PRIVATE mbgen_dsp_host)
  endif()
  if(test_name STREQUAL "test_install")
    target_compile_definitions(${test_name} PRIVATE
      MBGEN_BINARY_DIR="${PROJECT_BINARY_DIR}"
      MBGEN_CXX_COMPILER="${CMAKE_CXX_COMPILER}"
      MBGEN_CXX_COMPILER_LAUNCHER="${CMAKE_CXX_COMPILER_LAUNCHER}"
      MBGEN_SANITIZE_FLAGS="${MBGEN_SANITIZE}")
  endif()
  if(test_name STREQUAL "test_dsp_host")
    # Only this test sees the host DSP headers (their names, vector.h and matrix.h, are generic).
    target_link_libraries(${test_name} PRIVATE mbgen_dsp_host)
  endif()
  # Compiled generated code is cached per build tree, so a fresh build tests from cold.
  gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 900
                       ENVIRONMENT "MBGEN_CACHE_DIR=${CMAKE_BINARY_DIR}/test-cache")
endforeach()

# The labels, once ctest has the discovered tests' names (<executable>_TESTS); and the target
# that builds the executables with unit tests (all but those labelled otherwise as a whole).
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/labels.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/labels.cmake
               @ONLY)
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/labels.cmake)
set(MBGEN_UNIT_EXECUTABLES ${MBGEN_TEST_EXECUTABLES})
list(REMOVE_ITEM MBGEN_UNIT_EXECUTABLES test_firmware_targets test_firmware_host
     test_descriptor_firmware test_firmware_reconfiguration test_generator
     test_generated_golden test_install)
add_custom_target(unit-tests DEPENDS ${MBGEN_UNIT_EXECUTABLES})

# The unit tests that also run under ASan and UBSan in CI (scripts/test-sanitize.sh builds this
# target in build-sanitize/; docs/architecture.md says why these): the runtime's spatial algebra,
# dynamics and joint trees, the topology and descriptor readers, the controllers, EKF and their
# allocation checks, the closed loop across reconfigurations, and the command line's parsing and
# hostile input. The rest of the unit label (the generator, exports, profiler, DSP library,
# MuJoCo plant, long studies) is left to the Release build: compiling it sanitized would double
# CI's time.
set(MBGEN_SANITIZED_EXECUTABLES test_spatial test_dynamics test_tree test_physics test_topology
    test_descriptor test_control test_control_matrix test_control_allocation test_allocation
    test_ekf test_noise_bandwidth test_controller_registry test_cli test_hostile_input)
add_custom_target(sanitized-unit-tests DEPENDS ${MBGEN_SANITIZED_EXECUTABLES})
