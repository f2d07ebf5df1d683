gausshand_add_module(skeleton
  SOURCES skeleton.cc joints.cc
  DEPS gausshand::core)
