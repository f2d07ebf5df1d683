gausshand_add_test(gestures_test
  SOURCES features_test.cc rules_test.cc spotting_test.cc dollar_test.cc hmm_test.cc
          dynamic_test.cc engine_test.cc options_test.cc
  DEPS gausshand::gestures)
# The OSC test talks to a real liblo receiver on a loopback UDP port.
gausshand_add_test(gestures_osc_test SOURCES osc_test.cc DEPS gausshand::gestures PkgConfig::LIBLO)
# Gestures and events in poses.jsonl; with the CLI built, `gausshand gestures` end to end.
gausshand_add_test(gestures_poses_test SOURCES poses_gestures_test.cc
                   DEPS gausshand::gestures gausshand::io)
if(TARGET gausshand_cli)
  add_dependencies(gestures_poses_test gausshand_cli)
endif()
# Known answers for every shipped static gesture: the synth gestures motion's ground truth
# (gausshand::synth), look-alikes, and tracked poses (tests/gestures/data/).
gausshand_add_test(gestures_known_answer_test SOURCES known_answer_test.cc
                   DEPS gausshand::gestures gausshand::synth nlohmann_json::nlohmann_json)
