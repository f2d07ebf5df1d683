gausshand_add_module(model
  SOURCES hand_model.cc
  DEPS gausshand::skeleton
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
