gausshand_add_module(image
  SOURCES
    camera.cc
    image.cc
    plane_removal.cc
    quadtree.cc
    resample.cc
    hand_evidence.cc
    segmentation.cc
  DEPS gausshand::core)
