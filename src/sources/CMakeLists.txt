gausshand_add_module(sources
  SOURCES
    frame_source.cc
  DEPS gausshand::core gausshand::image
  PRIVATE_DEPS gausshand::io)
