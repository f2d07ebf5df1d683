gausshand_add_test(classic_test SOURCES contour_hand_test.cc DEPS gausshand::classic)
