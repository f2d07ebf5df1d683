gausshand_add_test(gltf_export_test SOURCES gltf_export_test.cc DEPS gausshand::io gausshand::model gausshand::core)
gausshand_add_test(io_formats_test SOURCES png_test.cc sequence_test.cc poses_test.cc corruption_test.cc
                   DEPS gausshand::io gausshand::core)
gausshand_add_test(evaluation_test SOURCES evaluation_test.cc
                   DEPS gausshand::io gausshand::core nlohmann_json::nlohmann_json)
gausshand_add_test(fit_quality_test SOURCES fit_quality_test.cc
                   DEPS gausshand::io gausshand::skeleton nlohmann_json::nlohmann_json)
gausshand_add_test(roc_test SOURCES roc_test.cc DEPS gausshand::io gausshand::core)
