gausshand_add_test(model_fitting_test SOURCES model_fitting_test.cc
                   DEPS gausshand::fitting gausshand::synth gausshand::io gausshand::model)
