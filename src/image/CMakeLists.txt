gausshand_add_module(image
  SOURCES
    camera.cc
    image.cc
  DEPS gausshand::core)
