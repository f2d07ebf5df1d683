# The gausshand program: one executable dispatching subcommands to RunX() functions, each
# in its own file. Subcommands are thin: parse flags, fill options, call the library.
find_package(CLI11 REQUIRED)
add_executable(gausshand_cli
  gausshand/main.cc
  gausshand/cli_common.cc
  gausshand/cmd_gestures.cc
  gausshand/cmd_gesture_eval.cc
  gausshand/cmd_dollar_eval.cc
  gausshand/cmd_train_gestures.cc
  gausshand/gesture_cli_util.cc
  gausshand/cmd_eval.cc
  gausshand/cmd_export_gltf.cc
  gausshand/cmd_fit_model.cc
  gausshand/cmd_info.cc
  gausshand/cmd_train_forest.cc
  gausshand/cmd_classify.cc
  gausshand/cmd_eval_guidance.cc
  gausshand/cmd_synth.cc
  gausshand/cmd_track.cc
  gausshand/track_classic.cc
  gausshand/cmd_live.cc
  gausshand/cmd_wrap_depth.cc
  gausshand/model_picture.cc
  gausshand/overlay.cc
  gausshand/tracking_switches.cc
)
set_target_properties(gausshand_cli PROPERTIES OUTPUT_NAME gausshand)
# The gesture subcommands draw their plots with OpenCV; `live` opens its window with
# highgui, which only this program links (the library modules stay free of GUI code).
target_link_libraries(gausshand_cli PRIVATE opencv_core opencv_imgproc opencv_imgcodecs opencv_highgui)
target_include_directories(gausshand_cli PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gausshand_cli PRIVATE gausshand::gausshand CLI11::CLI11 gausshand_warnings
                      nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)
target_compile_definitions(gausshand_cli PRIVATE
    GAUSSHAND_SOURCE_MODELS_DIR="${GAUSSHAND_SOURCE_MODELS_DIR}"
    GAUSSHAND_INSTALL_MODELS_DIR="${GAUSSHAND_INSTALL_MODELS_DIR}")
install(TARGETS gausshand_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Regenerates models/hand_sog.json and models/hand_sag.json from the WebXR hand mesh
# (docs/model_format.md). Not installed: a developer tool.
add_executable(gausshand_make_models make_models.cc gausshand/model_picture.cc gausshand/overlay.cc)
target_include_directories(gausshand_make_models PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/gausshand)
target_link_libraries(gausshand_make_models PRIVATE gausshand::mesh gausshand::model gausshand::tracker gausshand_warnings
                      opencv_core opencv_imgproc opencv_imgcodecs)
target_compile_definitions(gausshand_make_models PRIVATE
    GAUSSHAND_SOURCE_MODELS_DIR="${GAUSSHAND_SOURCE_MODELS_DIR}")

# The colour-view pictures of docs/multiview.md (the fitted model projected into every
# colour view of one frame). Not installed: a developer tool.
add_executable(gausshand_multiview_picture multiview_picture.cc)
target_link_libraries(gausshand_multiview_picture PRIVATE gausshand::tracker gausshand::io gausshand_warnings
                      opencv_core opencv_imgproc opencv_imgcodecs)
