# libFuzzer harnesses, one per loader (docs/reliability.md). Built only with
# -DGAUSSHAND_FUZZERS=ON and clang++, in a separate build folder:
#   CXX=clang++ cmake -S . -B build-fuzz -DGAUSSHAND_FUZZERS=ON -DBUILD_SHARED_LIBS=OFF \
#     -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all"
#   cmake --build build-fuzz --target gausshand_fuzzers
# tools/fuzz.sh does exactly that and runs each harness for a bounded time. Each harness
# links only the module whose loader it exercises.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GAUSSHAND_FUZZERS needs clang++ (libFuzzer): configure with CXX=clang++")
endif()

add_custom_target(gausshand_fuzzers)

# gausshand_add_fuzzer(NAME DEPS ...): tests/fuzz/NAME.cc -> executable NAME, plus a ctest
# that replays the seed corpus tests/fuzz/corpus/<NAME without fuzz_>/.
function(gausshand_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} gausshand_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(gausshand_fuzzers ${name})
  string(REGEX REPLACE "^fuzz_" "" corpus ${name})
  add_test(NAME ${name}_corpus
           COMMAND ${name} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus})
endfunction()

gausshand_add_fuzzer(fuzz_hand_model DEPS gausshand::model)
gausshand_add_fuzzer(fuzz_sequence DEPS gausshand::io)
gausshand_add_fuzzer(fuzz_png DEPS gausshand::io)
gausshand_add_fuzzer(fuzz_groundtruth DEPS gausshand::io)
gausshand_add_fuzzer(fuzz_poses DEPS gausshand::io)
gausshand_add_fuzzer(fuzz_hand_mesh DEPS gausshand::mesh)
gausshand_add_fuzzer(fuzz_forest DEPS gausshand::forest)
gausshand_add_fuzzer(fuzz_gesture_rules DEPS gausshand::gestures)
gausshand_add_fuzzer(fuzz_dollar_templates DEPS gausshand::gestures)
gausshand_add_fuzzer(fuzz_dynamic_models DEPS gausshand::gestures)
gausshand_add_fuzzer(fuzz_gltf_animation DEPS gausshand::mesh)
gausshand_add_fuzzer(fuzz_bridge_mapping DEPS gausshand::bridge)
gausshand_add_fuzzer(fuzz_skin_model DEPS gausshand::image)
