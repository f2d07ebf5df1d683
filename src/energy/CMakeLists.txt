gausshand_add_module(energy
  SOURCES energy.cc color_energy.cc
  DEPS gausshand::projection gausshand::model gausshand::image gausshand::skeleton
  PRIVATE_DEPS OpenMP::OpenMP_CXX)
