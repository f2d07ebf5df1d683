gausshand_add_test(gltf_export_test SOURCES gltf_export_test.cc DEPS gausshand::io gausshand::model gausshand::core
                   nlohmann_json::nlohmann_json)
gausshand_add_test(io_formats_test SOURCES png_test.cc sequence_test.cc poses_test.cc poses_contour_test.cc corruption_test.cc
                   DEPS gausshand::io gausshand::core)
