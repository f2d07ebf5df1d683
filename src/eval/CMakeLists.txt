gausshand_add_module(eval
  SOURCES
    evaluation.cc
    hands.cc
    fit_quality.cc
    roc.cc
    plot.cc
  DEPS gausshand::core gausshand::skeleton gausshand::image gausshand::io
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs opencv_imgproc)
