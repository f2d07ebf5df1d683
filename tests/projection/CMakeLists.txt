gausshand_add_test(projection_test SOURCES projection_test.cc DEPS gausshand::projection gausshand::skeleton gausshand::synth)
