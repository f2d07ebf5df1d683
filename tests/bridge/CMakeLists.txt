# The bridge: the mapping file and protocol lines, and the command queue against a slow
# mock robot on a loopback TCP port (mock_robot.h) and a liblo receiver for OSC.
gausshand_add_test(bridge_mapping_test SOURCES mapping_test.cc DEPS gausshand::bridge)
gausshand_add_test(bridge_queue_test SOURCES command_queue_test.cc DEPS gausshand::bridge PkgConfig::LIBLO)
