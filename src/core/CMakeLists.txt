gausshand_add_module(core
  SOURCES status.cc rotation.cc file_util.cc
  DEPS Eigen3::Eigen)
