gausshand_add_test(segmentation_quadtree_test SOURCES segmentation_test.cc hand_evidence_test.cc quadtree_test.cc resample_test.cc
                   DEPS gausshand::image)
gausshand_add_test(plane_removal_test SOURCES plane_removal_test.cc DEPS gausshand::image)
gausshand_add_test(color_image_test SOURCES skin_model_test.cc color_gaussians_test.cc DEPS gausshand::image)
