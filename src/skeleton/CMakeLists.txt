gausshand_add_module(skeleton
  SOURCES skeleton.cc joints.cc frames.cc
  DEPS gausshand::core)
