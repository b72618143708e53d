# libFuzzer targets (clang's -fsanitize=fuzzer): the topology reader, the resolved-model reader,
# the binary topology descriptor's decoder and resolver, the command line's value parsers and
# simulate's --disturbance parser. Configured by the top-level MBGEN_FUZZ option, in a tree
# whose every object is under the sanitizers of MBGEN_SANITIZE (ASan and UBSan by default);
# scripts/fuzz.sh runs them (docs/fuzzing.md).
set(MBGEN_FUZZ_FLAGS -fsanitize=fuzzer)

function(mbgen_fuzz_target name)
  add_executable(${name} ${ARGN})
  target_compile_options(${name} PRIVATE ${MBGEN_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${MBGEN_FUZZ_FLAGS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE mbgen_runtime mbgen_warnings)
endfunction()

mbgen_fuzz_target(fuzz_topology fuzz_topology.cpp)
mbgen_fuzz_target(fuzz_resolved_model fuzz_resolved_model.cpp)
mbgen_fuzz_target(fuzz_descriptor fuzz_descriptor.cpp)
# The value parsers live in the tool's own sources; compiled here once, with coverage, for both
# targets that read through them.
add_library(mbgen_fuzz_cli STATIC ${PROJECT_SOURCE_DIR}/cli/cli_common.cpp
            ${PROJECT_SOURCE_DIR}/cli/scenario_options.cpp)
target_compile_options(mbgen_fuzz_cli PRIVATE -fsanitize=fuzzer-no-link)
target_include_directories(mbgen_fuzz_cli PUBLIC ${PROJECT_SOURCE_DIR}/cli)
target_link_libraries(mbgen_fuzz_cli PUBLIC mbgen_runtime CLI11::CLI11 fmt::fmt
                      PRIVATE mbgen_warnings)
mbgen_fuzz_target(fuzz_cli_values fuzz_cli_values.cpp)
target_link_libraries(fuzz_cli_values PRIVATE mbgen_fuzz_cli)
mbgen_fuzz_target(fuzz_disturbance fuzz_disturbance.cpp)
target_link_libraries(fuzz_disturbance PRIVATE mbgen_fuzz_cli)
