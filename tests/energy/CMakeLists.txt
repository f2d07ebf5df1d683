gausshand_add_test(energy_test SOURCES energy_test.cc DEPS gausshand::energy)
gausshand_add_test(energy_share_frame_test SOURCES share_frame_test.cc DEPS gausshand::energy)
gausshand_add_test(color_energy_test SOURCES color_energy_test.cc DEPS gausshand::energy)
