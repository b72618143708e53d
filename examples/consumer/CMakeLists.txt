# A project of its own that uses an installed mbgen through its CMake package
# (docs/architecture.md, "Using mbgen from another project"):
#
#   cmake --install build --prefix /opt/mbgen                 # from mbgen's build
#   cmake -S examples/consumer -B consumer -DCMAKE_PREFIX_PATH=/opt/mbgen
#   cmake --build consumer
#   consumer/mass_matrix examples/topologies/pendulum2.json 0.3 -0.5
#
# mass_matrix needs only mbgen::runtime, which a MBGEN_RUNTIME_ONLY install provides too; with
# a full install (GiNaC found) generate_model links mbgen::generator as well.
# -DCONSUMER_REQUIRE_GENERATOR=ON asks for the generator component and fails without it.
cmake_minimum_required(VERSION 3.18)
project(mbgen_consumer LANGUAGES CXX)

option(CONSUMER_REQUIRE_GENERATOR "Fail unless mbgen::generator is installed" OFF)
if(CONSUMER_REQUIRE_GENERATOR)
  find_package(mbgen 0.1 REQUIRED COMPONENTS generator)
else()
  find_package(mbgen 0.1 REQUIRED)
endif()

add_executable(mass_matrix mass_matrix.cpp)
target_link_libraries(mass_matrix PRIVATE mbgen::runtime)

if(mbgen_generator_FOUND)
  add_executable(generate_model generate_model.cpp)
  target_link_libraries(generate_model PRIVATE mbgen::generator)
endif()
