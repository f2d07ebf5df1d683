find_package(GTest REQUIRED)
include(GoogleTest)

# gausshand_add_test(NAME SOURCES ... DEPS ...): one gtest executable, tests discovered by ctest.
# Tests find shipped models and shared data through these definitions, never by relative path.
function(gausshand_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main
                        gausshand_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
      GAUSSHAND_MODELS_DIR="${GAUSSHAND_SOURCE_MODELS_DIR}"
      GAUSSHAND_SHARED_DATA_DIR="${GAUSSHAND_SHARED_DATA_DIR}"
      GAUSSHAND_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

set(GAUSSHAND_TEST_DIRS core skeleton model image projection energy optimizer forest detection
    tracker fitting gestures synth io tools reliability)
foreach(m IN LISTS GAUSSHAND_TEST_DIRS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${m}/CMakeLists.txt)
    add_subdirectory(${m})
  endif()
endforeach()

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
