# The robot command bridge (docs/live.md, "The bridge"): gesture events to commands, a
# latest-wins queue and its TCP / OSC senders. POSIX sockets for TCP; liblo (through the
# gestures module's OscSender) for OSC.
find_package(Threads REQUIRED)
gausshand_add_module(bridge
  SOURCES
    mapping.cc
    command_queue.cc
    tcp_sender.cc
    osc_command_sender.cc
  DEPS gausshand::gestures
  PRIVATE_DEPS nlohmann_json::nlohmann_json Threads::Threads)
