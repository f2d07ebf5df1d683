gausshand_add_test(tracker_test SOURCES tracker_test.cc DEPS gausshand::tracker)
