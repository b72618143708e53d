# mbgen_runtime: the numeric side, for any topology at run time. Its stages, each a folder of
# include/mbgen/ and src/: topology (reading topology and resolved-model files, the module
# library, the resolved model), spatial (spatial algebra), dynamics (the recursive algorithms,
# the Chen-Yang reference engine), control (the freestanding controllers, EKF and trajectory
# table, header-only, also copied into firmware), plant (the freestanding RK4 step, joint limits
# and measurement noise, header-only, also copied into the firmware's host build), design (LQR,
# Hautus, Lyapunov), simulation (the closed loop, its outputs), and support (process runner,
# SHA-256).
file(GLOB_RECURSE MBGEN_RUNTIME_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)

# The built-in module library ships as data (runtime/modules/library.json) and is compiled in,
# so the tool needs no data files at run time.
set(MBGEN_MODULE_LIBRARY ${CMAKE_CURRENT_SOURCE_DIR}/modules/library.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${MBGEN_MODULE_LIBRARY})
file(READ ${MBGEN_MODULE_LIBRARY} MBGEN_MODULE_LIBRARY_TEXT)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/src/topology/builtin_modules.cpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/builtin_modules.cpp @ONLY)

add_library(mbgen_runtime STATIC ${MBGEN_RUNTIME_SOURCES}
            ${CMAKE_CURRENT_BINARY_DIR}/builtin_modules.cpp)
target_include_directories(mbgen_runtime
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(mbgen_runtime PUBLIC cxx_std_17)
target_link_libraries(mbgen_runtime
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt $<BUILD_INTERFACE:mbgen_warnings>)
target_compile_definitions(mbgen_runtime PUBLIC MBGEN_VERSION="${PROJECT_VERSION}")
set_target_properties(mbgen_runtime PROPERTIES POSITION_INDEPENDENT_CODE ON)
