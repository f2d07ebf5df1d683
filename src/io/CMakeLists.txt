gausshand_add_module(io
  SOURCES
    png.cc
    sequence.cc
    groundtruth.cc
    poses.cc
    gltf_export.cc
    gltf_render.cc
  DEPS gausshand::skeleton gausshand::image gausshand::model gausshand::mesh
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs opencv_imgproc)
