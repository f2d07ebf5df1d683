gausshand_add_module(synth
  SOURCES
    hand_scene.cc
    two_hands.cc
    motion.cc
    sensor_noise.cc
    synthesizer.cc
  DEPS gausshand::skeleton gausshand::image gausshand::mesh gausshand::io gausshand::optimizer
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_core opencv_imgproc)
