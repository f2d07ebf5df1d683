gausshand_add_test(skeleton_test SOURCES skeleton_test.cc joints_test.cc frames_test.cc DEPS gausshand::skeleton)
