gausshand_add_module(classic
  SOURCES
    contour_hand.cc
    classic_tracker.cc
  DEPS gausshand::core gausshand::image gausshand::skeleton gausshand::gestures
  PRIVATE_DEPS opencv_core opencv_imgproc)
