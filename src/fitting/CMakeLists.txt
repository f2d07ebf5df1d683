gausshand_add_module(fitting
  SOURCES
    fit_data.cc
    fit_solver.cc
    model_fitting.cc
    residuals.cc
    scale_search.cc
    shape.cc
    surface.cc
  DEPS gausshand::tracker gausshand::optimizer gausshand::energy gausshand::image gausshand::model
       gausshand::skeleton gausshand::mesh)
