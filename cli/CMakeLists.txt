# The mbgen command-line tool: one file per command (cmd_*.cpp), docs/cli.md. The MuJoCo plant
# is optional (plant/CMakeLists.txt): without it `simulate --plant mujoco` says so.
file(GLOB MBGEN_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(mbgen ${MBGEN_CLI_SOURCES})
target_link_libraries(mbgen PRIVATE mbgen_profile mbgen_firmware_writer mbgen_targets
                      mbgen_generator mbgen_runtime fmt::fmt CLI11::CLI11 mbgen_warnings)
if(TARGET mbgen_plant_mujoco)
  target_link_libraries(mbgen PRIVATE mbgen_plant_mujoco)
  target_compile_definitions(mbgen PRIVATE MBGEN_WITH_MUJOCO)
endif()
