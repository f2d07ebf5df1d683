gausshand_add_module(projection
  SOURCES projection.cc
  DEPS gausshand::model gausshand::image)
