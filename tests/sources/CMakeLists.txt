gausshand_add_test(sources_test SOURCES sequence_source_test.cc DEPS gausshand::sources gausshand::io gausshand::core)
