cmake_minimum_required(VERSION 3.18)
project(mbgen VERSION 0.1.0 LANGUAGES CXX C)

# At the top level, or a subproject (add_subdirectory, FetchContent) of another build: then
# the tests, the benchmarks and the install rules are off unless asked for.
string(COMPARE EQUAL "${CMAKE_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}" MBGEN_TOP_LEVEL)

option(MBGEN_RUNTIME_ONLY
       "Build only mbgen::runtime (numeric runtime, controllers): Eigen, fmt, nlohmann-json" OFF)
option(MBGEN_BUILD_TESTS "Build the test suite" ${MBGEN_TOP_LEVEL})
option(MBGEN_BUILD_BENCH "Build the benchmarks" ${MBGEN_TOP_LEVEL})
option(MBGEN_INSTALL "Generate the install rules and the CMake package" ${MBGEN_TOP_LEVEL})
option(MBGEN_WERROR "Treat warnings in mbgen's own code as errors" OFF)
set(MBGEN_SANITIZE "" CACHE STRING
    "Sanitizers for every target, as -fsanitize= takes them, e.g. address,undefined")

# Release unless the user asks otherwise: the runtime is benchmarked and the tests are heavy.
if(MBGEN_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(MBGEN_RUNTIME_ONLY AND (MBGEN_BUILD_TESTS OR MBGEN_BUILD_BENCH))
  # The tests and benchmarks need the generator, GoogleTest and KDL.
  message(STATUS "MBGEN_RUNTIME_ONLY: the tests and benchmarks are not built")
  set(MBGEN_BUILD_TESTS OFF)
  set(MBGEN_BUILD_BENCH OFF)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
if(NOT MBGEN_RUNTIME_ONLY)
  find_package(CLI11 REQUIRED)
endif()

# Warnings for the project's own code only (third-party headers are included as SYSTEM).
add_library(mbgen_warnings INTERFACE)
target_compile_options(mbgen_warnings INTERFACE -Wall -Wextra $<$<BOOL:${MBGEN_WERROR}>:-Werror>)

# Fuzzing (docs/fuzzing.md): clang, the libFuzzer targets (fuzz/) next to everything else,
# under ASan and UBSan unless MBGEN_SANITIZE names others. One sanitized tree, build-sanitize/
# (scripts/sanitize-tree.sh), builds both the fuzz targets and the unit tests, so the objects
# they share are compiled once.
option(MBGEN_FUZZ "Also build the libFuzzer targets (needs clang; implies sanitizers)" OFF)
if(MBGEN_FUZZ AND NOT MBGEN_SANITIZE)
  set(MBGEN_SANITIZE address,undefined)
endif()

# Sanitizers (docs/architecture.md): every target of this directory and below, compiled and
# linked with them; a report aborts the program, so a test that triggers one fails. The one
# set of sanitizer flags, for scripts/test-sanitize.sh and the fuzz targets alike.
if(MBGEN_SANITIZE)
  add_compile_options(-fsanitize=${MBGEN_SANITIZE} -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${MBGEN_SANITIZE})
  # GCC's flow analysis under ASan reports uninitialised values inside libstdc++ (std::regex,
  # std::function) that are not; the unsanitised -Werror build keeps the warning.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()

include(cmake/EmbedFiles.cmake)

if(MBGEN_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "MBGEN_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
endif()
if(MBGEN_FUZZ AND MBGEN_RUNTIME_ONLY)
  message(FATAL_ERROR "MBGEN_FUZZ needs the command line's sources (MBGEN_RUNTIME_ONLY=OFF)")
endif()

# The stages, in the order data flows through them (docs/architecture.md): topology -> resolved
# model -> numeric runtime | symbolic generator -> emitted code -> firmware folder -> targets;
# the profiler and the command line on top.
add_subdirectory(runtime)
add_library(mbgen::runtime ALIAS mbgen_runtime)
if(MBGEN_FUZZ)
  # Coverage for libFuzzer in the code the fuzz targets read through (the runtime; the targets
  # add it to their own sources); the rest of the tree, and so the unit tests, runs without it.
  target_compile_options(mbgen_runtime PRIVATE -fsanitize=fuzzer-no-link)
  add_subdirectory(fuzz)
endif()
if(NOT MBGEN_RUNTIME_ONLY)
  add_subdirectory(plant)   # MuJoCo as a plant, optional (plant/CMakeLists.txt)
  add_subdirectory(generator)
  add_library(mbgen::generator ALIAS mbgen_generator)
  add_subdirectory(targets)
  add_subdirectory(firmware)
  add_subdirectory(profile)
  add_subdirectory(cli)
endif()

if(MBGEN_INSTALL)
  include(cmake/Install.cmake)
endif()

if(MBGEN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MBGEN_BUILD_BENCH AND MBGEN_BUILD_TESTS)
  add_subdirectory(bench)
endif()
