gausshand_add_test(synth_test
  SOURCES
    sensor_noise_test.cc
    hand_scene_test.cc
    motion_test.cc
    synthesizer_test.cc
    options_test.cc
    color_region_test.cc
    color_conditions_test.cc
  DEPS gausshand::synth gausshand::io)
add_dependencies(synth_test gausshand_cli)
