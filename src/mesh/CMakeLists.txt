gausshand_add_module(mesh
  SOURCES
    hand_mesh.cc
    tinygltf_impl.cc
    rasterizer.cc
  DEPS gausshand::core gausshand::skeleton gausshand::model gausshand::image)
target_include_directories(gausshand_mesh PRIVATE ${TINYGLTF_INCLUDE_DIR})
