gausshand_add_test(hand_mesh_test SOURCES hand_mesh_test.cc
                   DEPS gausshand::mesh gausshand::model gausshand::core)
gausshand_add_test(rasterizer_test SOURCES rasterizer_test.cc DEPS gausshand::mesh)
