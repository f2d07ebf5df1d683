gausshand_add_module(fitting
  SOURCES model_fitting.cc
  DEPS gausshand::tracker gausshand::optimizer gausshand::energy gausshand::image gausshand::model
       gausshand::skeleton gausshand::mesh)
