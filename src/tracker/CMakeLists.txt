gausshand_add_module(tracker
  SOURCES tracker.cc detection_guide.cc confidence.cc
  DEPS gausshand::detection gausshand::optimizer gausshand::energy gausshand::projection gausshand::image gausshand::model gausshand::skeleton)
