# mbgen_firmware_writer: the firmware folder of a topology (docs/firmware.md). It carries the
# folder's skeleton (templates/firmware/), the Cortex-M4F board support
# (targets/cortex-m4/board/, as targets/cortex-m4/), the controller headers
# (runtime/include/mbgen/control/), the numeric runtime's (runtime/include/mbgen/dynamics/tree/),
# the descriptor decoder's (runtime/include/mbgen/topology/descriptor*.hpp)
# and the plant's headers for the host build (runtime/include/mbgen/plant/), compiled in.
file(GLOB_RECURSE MBGEN_FIRMWARE_SKELETON CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/templates/firmware/*)
mbgen_embed_files(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_skeleton.cpp
  HEADER mbgen/firmware/firmware.hpp NAMESPACE mbgen::firmware
  FUNCTION embedded_skeleton_files BASE ${PROJECT_SOURCE_DIR}/templates/firmware
  FILES ${MBGEN_FIRMWARE_SKELETON})
file(GLOB_RECURSE MBGEN_BOARD_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/targets/cortex-m4/board/*)
mbgen_embed_files(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_boards.cpp
  HEADER mbgen/firmware/firmware.hpp NAMESPACE mbgen::firmware
  FUNCTION embedded_board_files BASE ${PROJECT_SOURCE_DIR}/targets/cortex-m4/board
  PREFIX "targets/cortex-m4/" FILES ${MBGEN_BOARD_FILES})
file(GLOB MBGEN_CONTROL_HEADERS CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/runtime/include/mbgen/control/*.hpp)
mbgen_embed_files(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_control.cpp
  HEADER mbgen/firmware/firmware.hpp NAMESPACE mbgen::firmware
  FUNCTION embedded_control_headers BASE ${PROJECT_SOURCE_DIR}/runtime/include/mbgen/control
  FILES ${MBGEN_CONTROL_HEADERS})
file(GLOB MBGEN_TREE_HEADERS CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/runtime/include/mbgen/dynamics/tree/*.hpp)
mbgen_embed_files(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_tree.cpp
  HEADER mbgen/firmware/firmware.hpp NAMESPACE mbgen::firmware
  FUNCTION embedded_tree_headers BASE ${PROJECT_SOURCE_DIR}/runtime/include/mbgen/dynamics/tree
  FILES ${MBGEN_TREE_HEADERS})
# The freestanding descriptor decoder, resolver and hash (not the host's descriptor_io.hpp).
set(MBGEN_DESCRIPTOR_HEADERS descriptor.hpp descriptor_library.hpp descriptor_resolve.hpp
    descriptor_hash.hpp)
list(TRANSFORM MBGEN_DESCRIPTOR_HEADERS
     PREPEND ${PROJECT_SOURCE_DIR}/runtime/include/mbgen/topology/)
mbgen_embed_files(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_descriptor.cpp
  HEADER mbgen/firmware/firmware.hpp NAMESPACE mbgen::firmware
  FUNCTION embedded_descriptor_headers BASE ${PROJECT_SOURCE_DIR}/runtime/include/mbgen/topology
  FILES ${MBGEN_DESCRIPTOR_HEADERS})
file(GLOB MBGEN_PLANT_HEADERS CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/runtime/include/mbgen/plant/*.hpp)
mbgen_embed_files(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_plant.cpp
  HEADER mbgen/firmware/firmware.hpp NAMESPACE mbgen::firmware
  FUNCTION embedded_plant_headers BASE ${PROJECT_SOURCE_DIR}/runtime/include/mbgen/plant
  FILES ${MBGEN_PLANT_HEADERS})

# The MuJoCo organism of plant/ (C++11 over MuJoCo's C API), for the host build's MuJoCo plant.
mbgen_embed_files(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_mujoco.cpp
  HEADER mbgen/firmware/firmware.hpp NAMESPACE mbgen::firmware
  FUNCTION embedded_mujoco_organism_files BASE ${PROJECT_SOURCE_DIR}/plant FLAT
  FILES ${PROJECT_SOURCE_DIR}/plant/include/mbgen/plant/mujoco_organism.hpp
        ${PROJECT_SOURCE_DIR}/plant/src/mujoco_organism.cpp)

file(GLOB MBGEN_FIRMWARE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mbgen_firmware_writer STATIC ${MBGEN_FIRMWARE_SOURCES}
            ${CMAKE_CURRENT_BINARY_DIR}/embedded_skeleton.cpp
            ${CMAKE_CURRENT_BINARY_DIR}/embedded_boards.cpp
            ${CMAKE_CURRENT_BINARY_DIR}/embedded_control.cpp
            ${CMAKE_CURRENT_BINARY_DIR}/embedded_tree.cpp
            ${CMAKE_CURRENT_BINARY_DIR}/embedded_descriptor.cpp
            ${CMAKE_CURRENT_BINARY_DIR}/embedded_plant.cpp
            ${CMAKE_CURRENT_BINARY_DIR}/embedded_mujoco.cpp)
target_include_directories(mbgen_firmware_writer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mbgen_firmware_writer PUBLIC mbgen_generator
                      PRIVATE fmt::fmt mbgen_warnings)
