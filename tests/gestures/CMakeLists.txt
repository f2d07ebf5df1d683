gausshand_add_test(gestures_test
  SOURCES features_test.cc rules_test.cc spotting_test.cc dollar_test.cc
  DEPS gausshand::gestures)
