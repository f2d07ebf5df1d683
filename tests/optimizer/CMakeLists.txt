gausshand_add_test(optimizer_test SOURCES optimizer_test.cc DEPS gausshand::optimizer)
