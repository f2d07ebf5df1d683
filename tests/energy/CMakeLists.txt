gausshand_add_test(energy_test SOURCES energy_test.cc DEPS gausshand::energy)
