gausshand_add_test(evaluation_test SOURCES evaluation_test.cc fingertip_detection_test.cc
                   DEPS gausshand::eval gausshand::core nlohmann_json::nlohmann_json)
gausshand_add_test(fit_quality_test SOURCES fit_quality_test.cc
                   DEPS gausshand::eval gausshand::skeleton nlohmann_json::nlohmann_json)
gausshand_add_test(roc_test SOURCES roc_test.cc DEPS gausshand::eval gausshand::core)
gausshand_add_test(hands_eval_test SOURCES hands_test.cc DEPS gausshand::eval)
