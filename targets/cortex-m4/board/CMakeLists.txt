# Board support: an Arm Cortex-M4F with the memory map of the MPS2 AN386 (QEMU's mps2-an386).
# Added by the folder's CMakeLists.txt when cross compiling with this directory's toolchain file
# and -DMBGEN_BOARD=cortex-m4. Images:
#   <prefix>_firmware.elf  the deliverable: the control step at its rate on the (default) HAL
#   profile.elf            instruction counts of the model and control functions (QEMU -icount)
#   numeric_check.elf      the numeric fallback's results at a fixed state, bit for bit
#   profile_dense.elf      the same with the dense filter of the first version
#                          (control/ekf_dense.hpp), for mbgen profile's comparison
#   reconfigure.elf, reconfigure_robustness.elf  only with -DMBGEN_RECONFIGURE_INPUT_DIR=<dir
#                          holding reconfigure_input.h>: an event to another shape, counted, and
#                          bad descriptors refused (reconfigure.cpp)
#   replay.elf             only with -DMBGEN_REPLAY_INPUT_DIR=<dir holding replay_input.h>: a
#                          recorded measurement sequence through mbgen_fw_control_step
# The test images print over semihosting; run them with
#   qemu-system-arm -M mps2-an386 -nographic -semihosting-config enable=on,target=native \
#                   -icount shift=8 -kernel profile.elf
set(MBGEN_BOARD_DIR ${CMAKE_CURRENT_SOURCE_DIR})
get_filename_component(MBGEN_FOLDER_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

# The model's prefix, from the one generated header in model/.
file(GLOB MBGEN_MODEL_HEADERS ${MBGEN_FOLDER_DIR}/model/*_dynamics.h)
list(LENGTH MBGEN_MODEL_HEADERS MBGEN_MODEL_HEADER_COUNT)
if(NOT MBGEN_MODEL_HEADER_COUNT EQUAL 1)
  message(FATAL_ERROR "targets/cortex-m4: expected one model/*_dynamics.h, found "
                      "${MBGEN_MODEL_HEADER_COUNT}")
endif()
get_filename_component(MBGEN_MODEL_HEADER_NAME ${MBGEN_MODEL_HEADERS} NAME)
string(REGEX REPLACE "_dynamics\\.h$" "" MBGEN_PREFIX ${MBGEN_MODEL_HEADER_NAME})

set(MBGEN_LINKER_SCRIPT ${MBGEN_BOARD_DIR}/mps2_an386.ld)

# mbgen_m4_image(target output_name libraries sources...): libraries is a ;-list, in link order.
function(mbgen_m4_image target output_name libraries)
  add_executable(${target} ${MBGEN_BOARD_DIR}/startup.c ${ARGN})
  target_link_libraries(${target} PRIVATE ${libraries} m)
  target_include_directories(${target} PRIVATE ${MBGEN_BOARD_DIR})
  target_link_options(${target} PRIVATE -T${MBGEN_LINKER_SCRIPT}
                      -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${output_name}.map)
  # Linked by the C driver: the firmware's C++ needs nothing of libstdc++ (no new, delete,
  # exceptions, RTTI or guards), and anything that did would fail to link here.
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${output_name} SUFFIX ".elf"
                        LINK_DEPENDS ${MBGEN_LINKER_SCRIPT} LINKER_LANGUAGE C)
endfunction()

# The control step's C++ (the filter's and the control law's loops over matrices) at -O3, the
# rest at the toolchain's -Os: -Os lays those loops out with two branches per pass and reloads
# their bounds from the stack; -O3 takes the 12-joint step from about 187 000 to 166 000 weighted
# cycles (docs/targets.md). The generated model is straight-line code and stays at -Os.
target_compile_options(mbgen_firmware PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-O3>)

mbgen_m4_image(${MBGEN_PREFIX}_firmware ${MBGEN_PREFIX}_firmware mbgen_firmware
               ${MBGEN_BOARD_DIR}/firmware_main.c)

set(MBGEN_SEMIHOSTING ${MBGEN_BOARD_DIR}/sh_format.c ${MBGEN_BOARD_DIR}/semihosting.c)
mbgen_m4_image(mbgen_profile profile mbgen_firmware ${MBGEN_BOARD_DIR}/profile.c
               ${MBGEN_BOARD_DIR}/measure.c
               ${MBGEN_BOARD_DIR}/cycle_counter.c ${MBGEN_SEMIHOSTING})
target_compile_definitions(mbgen_profile PRIVATE MBGEN_PREFIX=${MBGEN_PREFIX}
                           MBGEN_MODEL_HEADER="${MBGEN_MODEL_HEADER_NAME}")

mbgen_m4_image(mbgen_numeric_check numeric_check mbgen_firmware ${MBGEN_BOARD_DIR}/numeric_check.c
               ${MBGEN_SEMIHOSTING})
# The control step again, built with the dense filter; linked before mbgen_firmware, whose
# model (and nothing else: every other symbol is already defined) it takes from there.
add_library(mbgen_firmware_dense STATIC ${MBGEN_FOLDER_DIR}/src/mbgen_firmware.cpp)
target_compile_definitions(mbgen_firmware_dense PRIVATE MBGEN_FW_DENSE_EKF)
target_include_directories(mbgen_firmware_dense PRIVATE
  $<TARGET_PROPERTY:mbgen_firmware,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_options(mbgen_firmware_dense PRIVATE
  $<TARGET_PROPERTY:mbgen_firmware,COMPILE_OPTIONS>)
target_compile_definitions(mbgen_firmware_dense PRIVATE
  $<TARGET_PROPERTY:mbgen_firmware,COMPILE_DEFINITIONS>)
set_target_properties(mbgen_firmware_dense PROPERTIES CXX_STANDARD 11 CXX_STANDARD_REQUIRED ON
                      CXX_EXTENSIONS OFF)
mbgen_m4_image(mbgen_profile_dense profile_dense "mbgen_firmware_dense;mbgen_firmware"
               ${MBGEN_BOARD_DIR}/profile.c ${MBGEN_BOARD_DIR}/measure.c
               ${MBGEN_BOARD_DIR}/cycle_counter.c
               ${MBGEN_SEMIHOSTING})
target_compile_definitions(mbgen_profile_dense PRIVATE MBGEN_PREFIX=${MBGEN_PREFIX}
                           MBGEN_MODEL_HEADER="${MBGEN_MODEL_HEADER_NAME}")

if(MBGEN_REPLAY_INPUT_DIR)
  mbgen_m4_image(mbgen_replay replay mbgen_firmware ${MBGEN_BOARD_DIR}/replay.c
                 ${MBGEN_SEMIHOSTING})
  target_include_directories(mbgen_replay PRIVATE ${MBGEN_REPLAY_INPUT_DIR})
endif()

if(MBGEN_RECONFIGURE_INPUT_DIR)
  # A reconfiguration to the shape of reconfigure_input.h (reconfigure.cpp): the event's stages
  # counted, and the bad descriptors refused. The control code at -O3, as mbgen_firmware's.
  foreach(image reconfigure reconfigure_robustness)
    mbgen_m4_image(mbgen_${image} ${image} mbgen_firmware ${MBGEN_BOARD_DIR}/reconfigure.cpp
                   ${MBGEN_BOARD_DIR}/measure.c ${MBGEN_BOARD_DIR}/cycle_counter.c
                   ${MBGEN_SEMIHOSTING})
    target_include_directories(mbgen_${image} PRIVATE ${MBGEN_RECONFIGURE_INPUT_DIR})
    target_compile_options(mbgen_${image} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:-O3>)
    set_target_properties(mbgen_${image} PROPERTIES CXX_STANDARD 11 CXX_STANDARD_REQUIRED ON
                          CXX_EXTENSIONS OFF)
  endforeach()
  target_compile_definitions(mbgen_reconfigure_robustness PRIVATE MBGEN_RECONF_ROBUSTNESS)
endif()
