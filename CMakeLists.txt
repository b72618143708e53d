cmake_minimum_required(VERSION 3.18)
project(mbgen VERSION 0.1.0 LANGUAGES CXX C)

# Release unless the user asks otherwise: the runtime is benchmarked and the tests are heavy.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MBGEN_BUILD_TESTS "Build the test suite" ON)
option(MBGEN_BUILD_BENCH "Build the benchmarks" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)

# Warnings for the project's own code only (third-party headers are included as SYSTEM).
add_library(mbgen_warnings INTERFACE)
target_compile_options(mbgen_warnings INTERFACE -Wall -Wextra)

include(cmake/EmbedFiles.cmake)

# Fuzzing (docs/fuzzing.md): clang, the runtime and the fuzz targets only, all instrumented.
option(MBGEN_FUZZ "Build only the runtime and the libFuzzer targets (needs clang)" OFF)
if(MBGEN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MBGEN_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
  add_subdirectory(runtime)
  add_subdirectory(fuzz)
  return()
endif()

# The stages, in the order data flows through them (docs/architecture.md): topology -> resolved
# model -> numeric runtime | symbolic generator -> emitted code -> firmware folder -> targets;
# the profiler and the command line on top.
add_subdirectory(runtime)
add_subdirectory(plant)   # MuJoCo as a plant, optional (plant/CMakeLists.txt)
add_subdirectory(generator)
add_subdirectory(targets)
add_subdirectory(firmware)
add_subdirectory(profile)
add_subdirectory(cli)

if(MBGEN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MBGEN_BUILD_BENCH AND MBGEN_BUILD_TESTS)
  add_subdirectory(bench)
endif()
