gausshand_add_module(image
  SOURCES
    camera.cc
    color_gaussians.cc
    image.cc
    mask_filter.cc
    plane_removal.cc
    quadtree.cc
    resample.cc
    hand_evidence.cc
    segmentation.cc
    skin_model.cc
  DEPS gausshand::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
