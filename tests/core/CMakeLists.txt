gausshand_add_test(core_test SOURCES rotation_test.cc status_test.cc statistics_test.cc assignment_test.cc DEPS gausshand::core)
gausshand_add_test(file_util_test SOURCES file_util_test.cc DEPS gausshand::core)
