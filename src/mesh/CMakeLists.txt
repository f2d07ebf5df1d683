gausshand_add_module(mesh
  SOURCES
    gltf_document.cc
    gltf_animation.cc
    hand_mesh.cc
    tinygltf_impl.cc
    rasterizer.cc
  DEPS gausshand::core gausshand::skeleton gausshand::model gausshand::image
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
target_include_directories(gausshand_mesh PRIVATE ${TINYGLTF_INCLUDE_DIR})
