gausshand_add_test(model_fitting_test SOURCES model_fitting_test.cc
                   DEPS gausshand::fitting gausshand::synth gausshand::io gausshand::model)

# Developer probe of the fitting cost (docs/model_fitting.md); not a test, not built by
# default. It reaches the fitting module's internal functions through src/fitting/fitting_internal.h.
add_executable(fit_cost_probe EXCLUDE_FROM_ALL fit_cost_probe.cc)
target_link_libraries(fit_cost_probe PRIVATE gausshand::fitting gausshand::tracker gausshand::io gausshand::synth
                      gausshand_test_paths gausshand_warnings)
target_include_directories(fit_cost_probe PRIVATE ${PROJECT_SOURCE_DIR}/src)
