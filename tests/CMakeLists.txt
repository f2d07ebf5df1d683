find_package(GTest REQUIRED)
include(GoogleTest)

# Tests find the source tree, shipped models, shared data and the gausshand program through
# support/test_paths.h, never by relative path. The absolute paths are compiled into this one
# generated file only, so every other test source is the same in every clone (ccache hits).
configure_file(support/test_paths.cc.in ${CMAKE_CURRENT_BINARY_DIR}/test_paths.configured.cc @ONLY)
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/test_paths.cc
     INPUT ${CMAKE_CURRENT_BINARY_DIR}/test_paths.configured.cc)
add_library(gausshand_test_paths STATIC ${CMAKE_CURRENT_BINARY_DIR}/test_paths.cc)
target_include_directories(gausshand_test_paths PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(gausshand_test_paths PRIVATE gausshand_warnings)

# gausshand_add_test(NAME SOURCES ... DEPS ... [ENVIRONMENT VAR=value ...]): one gtest
# executable, tests discovered by ctest; ENVIRONMENT is set for each test (e.g. the
# LD_LIBRARY_PATH that swaps in libfreenect's playback library, tests/sources).
function(gausshand_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;ENVIRONMENT" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main
                        gausshand_test_paths gausshand_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  if(ARG_ENVIRONMENT)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT 600 ENVIRONMENT "${ARG_ENVIRONMENT}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endfunction()

set(GAUSSHAND_TEST_DIRS core skeleton model image hands mesh projection energy optimizer forest detection
    tracker fitting gestures classic synth io eval sources bridge tools reliability)
foreach(m IN LISTS GAUSSHAND_TEST_DIRS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${m}/CMakeLists.txt)
    add_subdirectory(${m})
  endif()
endforeach()

# The Python bindings' pytest files (tests/python/), when the bindings are built.
if(GAUSSHAND_PYTHON AND GAUSSHAND_BUILD_TOOLS)
  add_subdirectory(python)
endif()

if(GAUSSHAND_FUZZERS)
  add_subdirectory(fuzz)
endif()

if(GAUSSHAND_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/CMakeLists.txt)
  add_subdirectory(benchmarks)
endif()

# Install the package into a temporary prefix and build a downstream project against it.
add_test(NAME install_and_consume
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${PROJECT_BINARY_DIR})
set_tests_properties(install_and_consume PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
