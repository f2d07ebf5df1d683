gausshand_add_test(detection_test SOURCES fingertips_test.cc pose_fit_test.cc DEPS gausshand::detection)
