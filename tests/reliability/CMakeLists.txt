# Reliability tests (docs/reliability.md): hostile input to every loader, the tracker on
# odd frames, determinism across runs and threads, and the command-line tools' error and
# atomic-output contract.
gausshand_add_test(reliability_bad_input_test SOURCES bad_input_test.cc
                   DEPS gausshand::io gausshand::model gausshand::forest gausshand::gestures
                        nlohmann_json::nlohmann_json)
target_compile_definitions(reliability_bad_input_test PRIVATE GAUSSHAND_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

gausshand_add_test(reliability_regression_test SOURCES regression_test.cc
                   DEPS gausshand::forest gausshand::io gausshand::model gausshand::gestures)

gausshand_add_test(reliability_tracker_test SOURCES tracker_odd_frames_test.cc determinism_test.cc
                   DEPS gausshand::tracker gausshand::model)

