gausshand_add_module(tracker
  SOURCES tracker.cc hypotheses.cc refinement.cc online_scale.cc detection_guide.cc confidence.cc color_views.cc
          multi_hand.cc
  DEPS gausshand::hands gausshand::detection gausshand::forest gausshand::optimizer gausshand::energy gausshand::projection gausshand::image gausshand::model gausshand::skeleton
  PRIVATE_DEPS OpenMP::OpenMP_CXX)
