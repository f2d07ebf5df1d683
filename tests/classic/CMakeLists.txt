gausshand_add_test(classic_test SOURCES contour_hand_test.cc DEPS gausshand::classic)
# `gausshand track --method classic` and `eval` end to end.
gausshand_add_test(classic_cli_test SOURCES classic_cli_test.cc DEPS gausshand::classic gausshand::io nlohmann_json::nlohmann_json)
if(TARGET gausshand_cli)
  add_dependencies(classic_cli_test gausshand_cli)
endif()
