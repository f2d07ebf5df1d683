gausshand_add_test(gestures_test
  SOURCES features_test.cc rules_test.cc spotting_test.cc dollar_test.cc hmm_test.cc
          dynamic_test.cc engine_test.cc
  DEPS gausshand::gestures)
# The OSC test talks to a real liblo receiver on a loopback UDP port.
gausshand_add_test(gestures_osc_test SOURCES osc_test.cc DEPS gausshand::gestures PkgConfig::LIBLO)
