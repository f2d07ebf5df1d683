gausshand_add_test(optimizer_test SOURCES optimizer_test.cc DEPS gausshand::optimizer)
gausshand_add_test(least_squares_test SOURCES least_squares_test.cc DEPS gausshand::optimizer)
