gausshand_add_module(forest
  SOURCES
    hand_region.cc
    forest.cc
    forest_io.cc
    trainer.cc
  DEPS gausshand::image
  PRIVATE_DEPS OpenMP::OpenMP_CXX)
