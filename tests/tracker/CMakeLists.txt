gausshand_add_test(tracker_test SOURCES tracker_test.cc DEPS gausshand::tracker)
gausshand_add_test(guidance_test SOURCES guidance_test.cc
                   DEPS gausshand::tracker gausshand::synth gausshand::mesh gausshand::io)
gausshand_add_test(confidence_test SOURCES confidence_test.cc DEPS gausshand::tracker gausshand::synth gausshand::mesh gausshand::io)
gausshand_add_test(threads_test SOURCES threads_test.cc DEPS gausshand::tracker gausshand::synth gausshand::mesh)
gausshand_add_test(multi_hand_test SOURCES multi_hand_test.cc DEPS gausshand::tracker gausshand::synth gausshand::mesh gausshand::io)
gausshand_add_test(color_tracking_test SOURCES color_tracking_test.cc DEPS gausshand::tracker)
