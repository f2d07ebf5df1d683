gausshand_add_test(model_test SOURCES hand_model_test.cc DEPS gausshand::model gausshand::core)
