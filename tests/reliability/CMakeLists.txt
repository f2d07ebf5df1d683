# Reliability tests (docs/reliability.md): hostile input to every loader, the tracker on
# odd frames, determinism across runs and threads, and the command-line tools' error and
# atomic-output contract.
gausshand_add_test(reliability_bad_input_test SOURCES bad_input_test.cc
                   DEPS gausshand::io gausshand::model gausshand::forest gausshand::gestures
                        nlohmann_json::nlohmann_json)

gausshand_add_test(reliability_regression_test SOURCES regression_test.cc
                   DEPS gausshand::forest gausshand::io gausshand::model gausshand::gestures
                        nlohmann_json::nlohmann_json)

gausshand_add_test(reliability_tracker_test SOURCES tracker_odd_frames_test.cc determinism_test.cc
                   DEPS gausshand::tracker gausshand::model)

# The fuzz harnesses replayed over their seed corpora and past crash inputs (no libFuzzer
# needed): tests/fuzz/corpus/<loader>/ holds both.
foreach(pair hand_model:model sequence:io png:io groundtruth:io poses:io hand_mesh:mesh
             forest:forest gesture_rules:gestures dollar_templates:gestures
             dynamic_models:gestures gltf_animation:io bridge_mapping:bridge skin_model:image)
  string(REPLACE ":" ";" pair ${pair})
  list(GET pair 0 loader)
  list(GET pair 1 module)
  set(target reliability_replay_${loader})
  add_executable(${target} fuzz_replay_main.cc ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_${loader}.cc)
  target_link_libraries(${target} PRIVATE gausshand::${module} gausshand_warnings)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  add_test(NAME ${target} COMMAND ${target} ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/${loader})
  set_tests_properties(${target} PROPERTIES TIMEOUT 300)
endforeach()

if(TARGET gausshand_cli)
  gausshand_add_test(reliability_cli_test SOURCES cli_test.cc
                     DEPS gausshand::io gausshand::model gausshand::skeleton)
  add_dependencies(reliability_cli_test gausshand_cli)
endif()
