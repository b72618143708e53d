find_package(benchmark REQUIRED)
file(GLOB MBGEN_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(bench_source ${MBGEN_BENCHES})
  get_filename_component(bench_name ${bench_source} NAME_WE)
  add_executable(${bench_name} ${bench_source})
  # The KDL models and random trees come from the tests' support library.
  target_link_libraries(${bench_name} PRIVATE mbgen_test_support mbgen_profile benchmark::benchmark
                        fmt::fmt mbgen_warnings)
endforeach()
# MuJoCo is the fourth engine of bench_dynamics when the plant library was built with it.
if(TARGET mbgen_plant_mujoco)
  target_link_libraries(bench_dynamics PRIVATE mbgen_plant_mujoco)
  target_compile_definitions(bench_dynamics PRIVATE MBGEN_BENCH_MUJOCO)
endif()
