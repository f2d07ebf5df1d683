gausshand_add_module(optimizer
  SOURCES optimizer.cc
  DEPS gausshand::energy)
