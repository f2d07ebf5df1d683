gausshand_add_module(tracker
  SOURCES tracker.cc detection_guide.cc
  DEPS gausshand::detection gausshand::optimizer gausshand::energy gausshand::image gausshand::model gausshand::skeleton)
