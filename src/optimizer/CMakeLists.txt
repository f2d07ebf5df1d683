gausshand_add_module(optimizer
  SOURCES
    least_squares.cc
    optimizer.cc
  DEPS gausshand::energy)
