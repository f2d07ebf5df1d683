gausshand_add_module(io
  SOURCES
    hand_mesh.cc
    tinygltf_impl.cc
    png.cc
    sequence.cc
    groundtruth.cc
    poses.cc
    evaluation.cc
    plot.cc
    roc.cc
    fit_quality.cc
    gltf_export.cc
  DEPS gausshand::skeleton gausshand::image gausshand::model
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs opencv_imgproc)
target_include_directories(gausshand_io PRIVATE ${TINYGLTF_INCLUDE_DIR})
