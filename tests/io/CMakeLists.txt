gausshand_add_test(hand_mesh_test SOURCES hand_mesh_test.cc DEPS gausshand::io gausshand::core)
