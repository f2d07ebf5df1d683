gausshand_add_module(core
  SOURCES status.cc rotation.cc file_util.cc statistics.cc
  DEPS Eigen3::Eigen)
