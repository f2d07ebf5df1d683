gausshand_add_module(detection
  SOURCES
    fingertips.cc
    pose_fit.cc
  DEPS gausshand::forest gausshand::skeleton gausshand::optimizer)
