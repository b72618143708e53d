# mbgen_generator: the symbolic generator. The recursive algorithms run on GiNaC expressions
# (expression builder, symbolic spatial algebra and dynamics), the C printer and the emitter
# fill the templates of templates/model/, and compiled_model compiles and loads the result.
find_package(PkgConfig REQUIRED)
pkg_check_modules(GINAC REQUIRED IMPORTED_TARGET ginac)

# The templates of the emitted files, and mbgen's host implementation of the Blackfin DSP
# library (written beside Blackfin-target code that is compiled on the host), compiled in.
file(GLOB MBGEN_MODEL_TEMPLATES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/templates/model/*.in)
mbgen_embed_files(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_model_templates.cpp
  HEADER mbgen/generator/templates.hpp NAMESPACE mbgen::generator
  FUNCTION embedded_model_templates BASE ${PROJECT_SOURCE_DIR}/templates/model
  STRIP_SUFFIX "\\.in" FILES ${MBGEN_MODEL_TEMPLATES})
file(GLOB MBGEN_DSP_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/targets/blackfin/dsp/include/*.h
     ${PROJECT_SOURCE_DIR}/targets/blackfin/dsp/src/*.c)
mbgen_embed_files(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_dsp_files.cpp
  HEADER mbgen/generator/templates.hpp NAMESPACE mbgen::generator
  FUNCTION embedded_dsp_files BASE ${PROJECT_SOURCE_DIR}/targets/blackfin/dsp FLAT
  FILES ${MBGEN_DSP_FILES})

file(GLOB MBGEN_GENERATOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mbgen_generator STATIC ${MBGEN_GENERATOR_SOURCES}
            ${CMAKE_CURRENT_BINARY_DIR}/embedded_model_templates.cpp
            ${CMAKE_CURRENT_BINARY_DIR}/embedded_dsp_files.cpp)
target_include_directories(mbgen_generator PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(mbgen_generator PUBLIC mbgen_runtime PkgConfig::GINAC ${CMAKE_DL_LIBS}
                      PRIVATE fmt::fmt $<BUILD_INTERFACE:mbgen_warnings>)

# generated/ holds the emitted code of the examples, checked in; generated/regenerate.txt lists
# the command that writes each folder. test_generated_golden reruns them and fails when a file is
# stale; `cmake --build build --target refresh-generated` runs them.
set(MBGEN_REGENERATE_LIST ${PROJECT_SOURCE_DIR}/generated/regenerate.txt)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${MBGEN_REGENERATE_LIST})
file(STRINGS ${MBGEN_REGENERATE_LIST} MBGEN_REGENERATE_LINES REGEX "^mbgen ")
set(MBGEN_REFRESH_COMMANDS "")
foreach(line ${MBGEN_REGENERATE_LINES})
  string(REGEX REPLACE "^mbgen " "" arguments "${line}")
  separate_arguments(arguments UNIX_COMMAND "${arguments}")
  list(APPEND MBGEN_REFRESH_COMMANDS COMMAND $<TARGET_FILE:mbgen> ${arguments} --quiet)
endforeach()
add_custom_target(refresh-generated
  ${MBGEN_REFRESH_COMMANDS}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  DEPENDS mbgen
  COMMENT "Regenerating generated/ by the commands of generated/regenerate.txt")
