gausshand_add_test(forest_test SOURCES forest_test.cc options_test.cc DEPS gausshand::forest)
