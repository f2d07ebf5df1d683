gausshand_add_module(classic
  SOURCES
    contour_hand.cc
    classic_tracker.cc
    classic_hands.cc
  DEPS gausshand::core gausshand::image gausshand::skeleton gausshand::gestures gausshand::hands
  PRIVATE_DEPS opencv_core opencv_imgproc)
