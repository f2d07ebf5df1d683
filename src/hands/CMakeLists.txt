# Finding several hands in a depth frame (two-step density clustering: a voxel grid, then a k-d tree,
# nanoflann, header-only) and their identities and left/right labels over time
# (docs/two_hands.md).
find_package(nanoflann REQUIRED)
gausshand_add_module(hands
  SOURCES
    hand_finder.cc
    identity.cc
  DEPS gausshand::image gausshand::skeleton
  PRIVATE_DEPS nanoflann::nanoflann)
