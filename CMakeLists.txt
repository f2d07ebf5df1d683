cmake_minimum_required(VERSION 3.16)
project(gausshand VERSION 0.1.0 LANGUAGES CXX)

# gausshand: real-time model-based articulated hand tracking on a CPU.
# One library target per module (see docs/architecture.md); dependencies point one way and
# are written out in each module's CMakeLists.txt so the linker checks the architecture.

option(GAUSSHAND_BUILD_TESTS "Build the unit tests" ON)
option(GAUSSHAND_BUILD_TOOLS "Build the gausshand command-line program" ON)
option(GAUSSHAND_BUILD_BENCHMARKS "Build the Google benchmark programs" ON)
option(GAUSSHAND_WERROR "Treat compiler warnings as errors (CI)" OFF)
option(GAUSSHAND_FUZZERS "Build libFuzzer harnesses (needs clang)" OFF)
option(BUILD_SHARED_LIBS "Build shared libraries" ON)
# Extra compile options for the library modules only (not tests or tools), after the
# configuration's flags: the sanitizer build (tools/test.sh --sanitize) compiles everything
# at -O1 for compile time and the modules, where the tests spend their time, at -O2.
set(GAUSSHAND_MODULE_CXX_FLAGS "" CACHE STRING "Extra compile options for the library modules")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
include(cmake/GausshandOpenCV.cmake)
find_package(Ceres REQUIRED)
find_package(OpenMP REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBLO REQUIRED IMPORTED_TARGET liblo)
find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
# Optional camera backends of the sources module (src/sources/CMakeLists.txt, docs/sources.md).
pkg_check_modules(FREENECT QUIET IMPORTED_TARGET libfreenect)
pkg_check_modules(OPENNI2 QUIET IMPORTED_TARGET libopenni2)

# Flags applied to every gausshand target (not to consumers).
add_library(gausshand_warnings INTERFACE)
target_compile_options(gausshand_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-psabi
                       $<$<BOOL:${GAUSSHAND_WERROR}>:-Werror>)

# gausshand_add_module(NAME SOURCES ... DEPS ... PRIVATE_DEPS ...)
# Defines the library gausshand_NAME (alias gausshand::NAME), installed and exported.
function(gausshand_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(gausshand_${name} ${ARG_SOURCES})
  add_library(gausshand::${name} ALIAS gausshand_${name})
  set_target_properties(gausshand_${name} PROPERTIES EXPORT_NAME ${name}
                        OUTPUT_NAME gausshand_${name})
  target_include_directories(gausshand_${name} PUBLIC
      $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
      PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(gausshand_${name} PUBLIC ${ARG_DEPS}
                        PRIVATE ${ARG_PRIVATE_DEPS} $<BUILD_INTERFACE:gausshand_warnings>)
  install(TARGETS gausshand_${name} EXPORT gausshandTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  if(GAUSSHAND_MODULE_CXX_FLAGS)
    separate_arguments(module_flags UNIX_COMMAND "${GAUSSHAND_MODULE_CXX_FLAGS}")
    target_compile_options(gausshand_${name} PRIVATE ${module_flags})
  endif()
  set_property(GLOBAL APPEND PROPERTY GAUSSHAND_MODULES gausshand_${name})
endfunction()

# Modules, lowest first (docs/design.md, "Modules").
set(GAUSSHAND_MODULE_DIRS core skeleton model image hands mesh projection energy optimizer forest detection
    tracker fitting gestures classic synth io eval sources bridge)
# Directory with shipped defaults (models/: hand models, forest, gesture files), compiled
# into the core library (core/shipped_models.h) so that the library and the tools find them
# without relative paths: the source tree first, the install tree as fallback.
set(GAUSSHAND_SOURCE_MODELS_DIR ${PROJECT_SOURCE_DIR}/models)
set(GAUSSHAND_INSTALL_MODELS_DIR ${CMAKE_INSTALL_FULL_DATADIR}/gausshand/models)
foreach(m IN LISTS GAUSSHAND_MODULE_DIRS)
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/${m}/CMakeLists.txt)
    add_subdirectory(src/${m})
  endif()
endforeach()

# The Python bindings (src/python/, docs/python.md): GAUSSHAND_BUILD_PYTHON (AUTO: on when
# pybind11 and NumPy are found for Python3_EXECUTABLE, by default /usr/bin/python3).
include(cmake/GausshandPython.cmake)
if(GAUSSHAND_PYTHON)
  add_subdirectory(src/python)
endif()

get_property(GAUSSHAND_MODULES GLOBAL PROPERTY GAUSSHAND_MODULES)
add_library(gausshand INTERFACE)
add_library(gausshand::gausshand ALIAS gausshand)
target_link_libraries(gausshand INTERFACE ${GAUSSHAND_MODULES})
install(TARGETS gausshand EXPORT gausshandTargets)
install(DIRECTORY include/gausshand DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/gausshand/models)

include(CMakePackageConfigHelpers)
install(EXPORT gausshandTargets NAMESPACE gausshand::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gausshand)
configure_package_config_file(cmake/gausshandConfig.cmake.in
    ${PROJECT_BINARY_DIR}/gausshandConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gausshand)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/gausshandConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/gausshandConfig.cmake
              ${PROJECT_BINARY_DIR}/gausshandConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gausshand)

# Real data kept outside the repository (../shared/data); tests that need it skip when absent.
if(DEFINED ENV{GAUSSHAND_SHARED_DATA_DIR})
  set(GAUSSHAND_SHARED_DATA_DIR $ENV{GAUSSHAND_SHARED_DATA_DIR})
else()
  get_filename_component(GAUSSHAND_SHARED_DATA_DIR ${PROJECT_SOURCE_DIR}/../shared/data ABSOLUTE)
endif()

if(GAUSSHAND_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(GAUSSHAND_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
