# The firmware folder's own build (see README.md). The library mbgen_firmware holds the model,
# the control step and the default HAL; on the host, <prefix>_host runs it against the plant.
#   cmake -S . -B build && cmake --build build           host build
#   cmake -S . -B build-m4 -DCMAKE_TOOLCHAIN_FILE=targets/cortex-m4/arm-none-eabi.cmake \
#         -DMBGEN_BOARD=cortex-m4                        a Cortex-M4F image
cmake_minimum_required(VERSION 3.13)
project(mbgen_firmware C CXX)

# MBGEN_FW_PREFIX (the model's C prefix) and MBGEN_FW_TARGET (portable or blackfin).
include(${CMAKE_CURRENT_SOURCE_DIR}/mbgen_firmware.cmake)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()
option(MBGEN_FW_WARNINGS "Compile with -Wall -Wextra" ON)
set(MBGEN_FW_PLANT rk4 CACHE STRING "The host build's plant: rk4 (the model in double) or mujoco")

# Capacities (docs/firmware.md): the most joints and modules of any topology the firmware
# holds; empty: the largest topology of the registry (src/mbgen_firmware.h).
set(MBGEN_FW_MAX_DOF "" CACHE STRING "Most joints of a topology the firmware holds (empty: the largest registered)")
set(MBGEN_FW_MAX_MODULES "" CACHE STRING "Most modules of a topology the firmware holds (empty: the largest registered)")

set(MBGEN_FW_MODEL_SOURCES)
foreach(model IN LISTS MBGEN_FW_MODELS)
  list(APPEND MBGEN_FW_MODEL_SOURCES model/${model}_dynamics.c)
endforeach()
add_library(mbgen_firmware STATIC
  ${MBGEN_FW_MODEL_SOURCES}
  src/mbgen_firmware.cpp
  src/mbgen_numeric.cpp
  src/mbgen_hal_default.c)
target_include_directories(mbgen_firmware PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/model
  ${CMAKE_CURRENT_SOURCE_DIR}/control
  ${CMAKE_CURRENT_SOURCE_DIR}/numeric
  ${CMAKE_CURRENT_SOURCE_DIR}/src)
if(MBGEN_FW_MAX_DOF)
  target_compile_definitions(mbgen_firmware PUBLIC MBGEN_FW_MAX_DOF=${MBGEN_FW_MAX_DOF}
                             MBGEN_NUMERIC_CAPACITY=${MBGEN_FW_MAX_DOF})
endif()
if(MBGEN_FW_MAX_MODULES)
  target_compile_definitions(mbgen_firmware PUBLIC MBGEN_FW_MAX_MODULES=${MBGEN_FW_MAX_MODULES}
                             MBGEN_NUMERIC_MAX_MODULES=${MBGEN_FW_MAX_MODULES})
endif()
set_target_properties(mbgen_firmware PROPERTIES
  C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
  CXX_STANDARD 11 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
# The firmware's C++ is freestanding in spirit: no exceptions, no run-time type information.
target_compile_options(mbgen_firmware PRIVATE
  $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti>)
if(MBGEN_FW_WARNINGS)
  target_compile_options(mbgen_firmware PRIVATE -Wall -Wextra)
endif()
find_library(MBGEN_FW_LIBM m)
if(MBGEN_FW_LIBM)
  target_link_libraries(mbgen_firmware PUBLIC ${MBGEN_FW_LIBM})
endif()

if(MBGEN_FW_TARGET STREQUAL "blackfin")
  # Matrix work through the Blackfin DSP library (vector.h, matrix.h). A Blackfin toolchain
  # brings its own; on any other machine, mbgen's implementation in dsp/ stands in.
  target_compile_definitions(mbgen_firmware PUBLIC MBGEN_BLACKFIN_DSP)
  if(NOT CMAKE_CROSSCOMPILING)
    add_library(mbgen_dsp_host STATIC dsp/dsp_vector.c dsp/dsp_matrix.c)
    target_include_directories(mbgen_dsp_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/dsp)
    set_target_properties(mbgen_dsp_host PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                          C_EXTENSIONS OFF)
    target_link_libraries(mbgen_firmware PUBLIC mbgen_dsp_host)
  endif()
endif()

if(NOT CMAKE_CROSSCOMPILING)
  # The host build: the firmware against the plant (the model in double, RK4), writing the CSV
  # of `mbgen simulate`.
  add_executable(${MBGEN_FW_PREFIX}_host host/main.cpp
                 host/${MBGEN_FW_PREFIX}_plant_dynamics.c)
  target_include_directories(${MBGEN_FW_PREFIX}_host PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/host)
  target_link_libraries(${MBGEN_FW_PREFIX}_host PRIVATE mbgen_firmware)
  set_target_properties(${MBGEN_FW_PREFIX}_host PROPERTIES
    C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
    CXX_STANDARD 11 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  if(MBGEN_FW_WARNINGS)
    target_compile_options(${MBGEN_FW_PREFIX}_host PRIVATE -Wall -Wextra)
  endif()
  if(MBGEN_FW_PLANT STREQUAL "mujoco")
    include(${CMAKE_CURRENT_SOURCE_DIR}/host/mujoco.cmake)
  endif()
endif()

# Board support for cross builds (targets/<board>/CMakeLists.txt), chosen with -DMBGEN_BOARD=...
if(CMAKE_CROSSCOMPILING AND MBGEN_BOARD)
  add_subdirectory(targets/${MBGEN_BOARD})
endif()
