# End-to-end tests of the gausshand program and the scripts in tools/.
gausshand_add_test(gltf_validator_test SOURCES gltf_validator_test.cc
                   DEPS gausshand::io gausshand::model gausshand::skeleton)
add_dependencies(gltf_validator_test gausshand_cli)

gausshand_add_test(info_picture_test SOURCES info_picture_test.cc DEPS gausshand::io)
add_dependencies(info_picture_test gausshand_cli)

gausshand_add_test(track_cli_test SOURCES track_cli_test.cc DEPS gausshand::io nlohmann_json::nlohmann_json)
add_dependencies(track_cli_test gausshand_cli)

gausshand_add_test(gesture_eval_cli_test SOURCES gesture_eval_cli_test.cc)
add_dependencies(gesture_eval_cli_test gausshand_cli)

gausshand_add_test(fit_model_cli_test SOURCES fit_model_cli_test.cc
                   DEPS gausshand::fitting gausshand::synth gausshand::model gausshand::io)
add_dependencies(fit_model_cli_test gausshand_cli)

gausshand_add_test(cli_options_test SOURCES cli_options_test.cc)
add_dependencies(cli_options_test gausshand_cli)
gausshand_add_test(frames_cli_test SOURCES frames_cli_test.cc
                   DEPS gausshand::io gausshand::model gausshand::skeleton nlohmann_json::nlohmann_json)
add_dependencies(frames_cli_test gausshand_cli)
# `gausshand live` end to end (headless, the bridge against a mock robot, the window under
# Xvfb when it is installed).
gausshand_add_test(live_cli_test SOURCES live_cli_test.cc DEPS gausshand::io gausshand::bridge)
add_dependencies(live_cli_test gausshand_cli)
gausshand_add_test(drop_queue_test SOURCES drop_queue_test.cc)
target_include_directories(drop_queue_test PRIVATE ${PROJECT_SOURCE_DIR}/tools/gausshand)
# `gausshand live --source kinect1` on a fakenect recording (libfreenect's playback library
# first in the library path, as for the kinect1 source tests in tests/sources/).
if(GAUSSHAND_WITH_FREENECT AND GAUSSHAND_FAKENECT_LIBRARY)
  get_filename_component(fakenect_dir ${GAUSSHAND_FAKENECT_LIBRARY} DIRECTORY)
  gausshand_add_test(live_kinect_test SOURCES live_kinect_test.cc
                     DEPS gausshand::io gausshand_fakenect_recording
                     ENVIRONMENT "LD_LIBRARY_PATH=${fakenect_dir}")
  add_dependencies(live_kinect_test gausshand_cli)
endif()
