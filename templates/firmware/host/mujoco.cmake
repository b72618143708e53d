# The host build against MuJoCo (cmake -DMBGEN_FW_PLANT=mujoco): host/mujoco_host_plant.cpp and
# host/mujoco_organism.cpp in place of the RK4 plant. Needs MuJoCo (Debian: libmujoco-dev).
find_package(mujoco REQUIRED)
# Debian's package names /usr/include/libqhull_r/, which only libqhull-dev provides and MuJoCo's
# headers do not need: keep the include folders that exist.
get_target_property(MBGEN_FW_MUJOCO_INCLUDES mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
set(MBGEN_FW_MUJOCO_EXISTING "")
foreach(folder ${MBGEN_FW_MUJOCO_INCLUDES})
  if(EXISTS ${folder})
    list(APPEND MBGEN_FW_MUJOCO_EXISTING ${folder})
  endif()
endforeach()
set_target_properties(mujoco::mujoco PROPERTIES
                      INTERFACE_INCLUDE_DIRECTORIES "${MBGEN_FW_MUJOCO_EXISTING}")

target_sources(${MBGEN_FW_PREFIX}_host PRIVATE host/mujoco_host_plant.cpp
               host/mujoco_organism.cpp)
target_compile_definitions(${MBGEN_FW_PREFIX}_host PRIVATE MBGEN_FW_MUJOCO
                           MBGEN_FW_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(${MBGEN_FW_PREFIX}_host PRIVATE mujoco::mujoco)
# main.cpp's RK4 step stays in the source, unused by this build.
target_compile_options(${MBGEN_FW_PREFIX}_host PRIVATE -Wno-unused-function)
