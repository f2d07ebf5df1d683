gausshand_add_module(tracker
  SOURCES tracker.cc
  DEPS gausshand::optimizer gausshand::energy gausshand::image gausshand::model gausshand::skeleton)
