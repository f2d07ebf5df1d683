// The command queue against a slow mock robot on loopback (tests/bridge/mock_robot.h):
// Push() returns while the robot still holds the first command (shown by synchronization,
// not by timing), the newest command wins and no stale one is sent after a newer one, a
// dropped connection is survived and reconnected, a robot that is not there or refuses
// does not block, and the OSC sender's messages arrive at a liblo receiver.
#include "gausshand/bridge/command_queue.h"

#include <gtest/gtest.h>
#include <lo/lo.h>

#include <chrono>
#include <cstring>
#include <future>
#include <mutex>
#include <thread>

#include "bridge/mock_robot.h"

namespace gausshand {
namespace {

using testing_support::MockRobot;

BridgeTarget TargetFor(int port) {
  BridgeTarget target;
  target.protocol = BridgeProtocol::kTcp;
  target.host = "127.0.0.1";
  target.port = port;
  target.reconnect_min_s = 0.01;
  target.reconnect_max_s = 0.05;
  return target;
}

std::unique_ptr<CommandQueue> MakeQueue(const BridgeTarget& target) {
  std::unique_ptr<CommandSender> sender;
  EXPECT_TRUE(MakeCommandSender(target, &sender).ok());
  return std::make_unique<CommandQueue>(std::move(sender), target);
}

BridgeCommand Command(const std::string& name, int frame) {
  BridgeCommand c;
  c.name = name;
  c.arguments_json = "{\"frame\":" + std::to_string(frame) + "}";
  c.event.type = GestureEventType::kDynamic;
  c.event.name = "closed_open_forward";
  c.event.frame = frame;
  return c;
}

// Starts `robot` and returns a queue that sends to it.
std::unique_ptr<CommandQueue> QueueTo(MockRobot* robot) {
  EXPECT_TRUE(robot->Start());
  return MakeQueue(TargetFor(robot->port()));
}

// Waits (hang guard only) until `done(stats)` holds.
template <typename Predicate>
bool WaitForStats(const CommandQueue& queue, Predicate done) {
  for (int i = 0; i < 2000; ++i) {
    if (done(queue.stats())) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

TEST(CommandQueue, PushNeverWaitsForABusyRobot) {
  MockRobot::Options options;
  options.hold_first = true;
  MockRobot robot(options);
  auto queue = QueueTo(&robot);
  EXPECT_EQ(queue->Push(Command("first", 0)), 1u);
  ASSERT_TRUE(robot.WaitForCommands(1));
  ASSERT_TRUE(robot.holding());
  // The robot holds command 1 and acks nothing until Release(): every push below must
  // return anyway. They run on another thread so that a Push() that waited would show as a
  // failure (the guard releases the robot) instead of hanging the test.
  constexpr int kPushes = 200;
  auto pushes = std::async(std::launch::async, [&] {
    for (int i = 1; i <= kPushes; ++i) queue->Push(Command("move", i));
  });
  const bool returned = pushes.wait_for(std::chrono::seconds(20)) == std::future_status::ready;
  // Read while the robot still holds command 1 (after Release() it may be acked any time).
  const bool still_held = robot.holding();
  CommandQueueStats stats = queue->stats();
  robot.Release();
  pushes.wait();
  ASSERT_TRUE(returned) << "Push() waited for the robot";
  EXPECT_TRUE(still_held);
  EXPECT_EQ(stats.pushed, kPushes + 1);
  EXPECT_EQ(stats.superseded, kPushes - 1);  // all but the newest waited and were replaced
  EXPECT_EQ(stats.sent, 0);                  // command 1 is not acknowledged yet

  // Once the robot is free it gets the newest command, never one of the superseded ones.
  ASSERT_TRUE(robot.WaitForCommands(2));
  queue->Close(10.0);
  stats = queue->stats();
  const std::vector<BridgeCommand> received = robot.received();
  ASSERT_EQ(received.size(), 2u);
  EXPECT_EQ(received[0].sequence, 1u);
  EXPECT_EQ(received[0].name, "first");
  EXPECT_EQ(received[1].sequence, static_cast<uint64_t>(kPushes + 1));
  EXPECT_EQ(received[1].event.frame, kPushes);
  EXPECT_EQ(received[1].arguments_json, "{\"frame\":" + std::to_string(kPushes) + "}");
  EXPECT_EQ(stats.sent, 2);
  EXPECT_EQ(stats.failed, 0);
  EXPECT_EQ(stats.unsent_at_close, 0);
  EXPECT_EQ(stats.last_sent_sequence, static_cast<uint64_t>(kPushes + 1));
  EXPECT_TRUE(robot.bad_lines().empty());
}

TEST(CommandQueue, SlowRobotGetsNoStaleCommand) {
  MockRobot::Options options;
  options.ack_delay = std::chrono::milliseconds(200);
  MockRobot robot(options);
  auto queue = QueueTo(&robot);
  constexpr int kPushes = 40;
  for (int i = 1; i <= kPushes; ++i) {
    queue->Push(Command("move", i));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));  // a tracker's frame rate
  }
  queue->Close(20.0);  // the newest command is delivered before Close returns
  const CommandQueueStats stats = queue->stats();
  const std::vector<BridgeCommand> received = robot.received();
  ASSERT_FALSE(received.empty());
  for (size_t i = 1; i < received.size(); ++i)
    EXPECT_GT(received[i].sequence, received[i - 1].sequence) << "a stale command after a newer one";
  EXPECT_EQ(received.back().sequence, static_cast<uint64_t>(kPushes));
  EXPECT_EQ(stats.sent, static_cast<int64_t>(received.size()));
  EXPECT_EQ(stats.sent + stats.superseded, kPushes);
  EXPECT_EQ(stats.failed, 0);
}

TEST(CommandQueue, SurvivesADroppedConnection) {
  MockRobot::Options options;
  options.drop_after = 1;  // the robot reads command 1 and hangs up without acking it
  MockRobot robot(options);
  auto queue = QueueTo(&robot);
  queue->Push(Command("lost", 1));
  ASSERT_TRUE(robot.WaitForCommands(1));
  ASSERT_TRUE(WaitForStats(*queue, [](const CommandQueueStats& s) { return s.failed == 1; }));
  // At most once: the lost command is not repeated; the next one goes out on a new connection.
  queue->Push(Command("next", 2));
  ASSERT_TRUE(robot.WaitForCommands(2));
  queue->Close(10.0);
  const CommandQueueStats stats = queue->stats();
  const std::vector<BridgeCommand> received = robot.received();
  ASSERT_EQ(received.size(), 2u);
  EXPECT_EQ(received[0].name, "lost");
  EXPECT_EQ(received[1].name, "next");
  EXPECT_EQ(robot.connections(), 2);
  EXPECT_EQ(stats.failed, 1);
  EXPECT_EQ(stats.sent, 1);
  EXPECT_EQ(stats.connects, 2);
  EXPECT_NE(stats.last_error.find("closed the connection"), std::string::npos) << stats.last_error;
}

TEST(CommandQueue, AbsentRobotNeverBlocks) {
  // A port nobody listens on: bound, then closed.
  int port = 0;
  {
    MockRobot probe({});
    ASSERT_TRUE(probe.Start());
    port = probe.port();
  }
  auto queue = MakeQueue(TargetFor(port));
  for (int i = 1; i <= 50; ++i) queue->Push(Command("move", i));
  ASSERT_TRUE(WaitForStats(*queue, [](const CommandQueueStats& s) { return s.connect_failures >= 2; }));
  queue->Close(0.0);
  const CommandQueueStats stats = queue->stats();
  EXPECT_EQ(stats.sent, 0);
  EXPECT_EQ(stats.superseded, 49);
  EXPECT_EQ(stats.unsent_at_close, 1);
  EXPECT_NE(stats.last_error.find("tcp 127.0.0.1:" + std::to_string(port)), std::string::npos)
      << stats.last_error;
  queue->Push(Command("late", 51));  // after Close: counted, not sent, no crash
  EXPECT_EQ(queue->stats().unsent_at_close, 2);
}

TEST(CommandQueue, RefusedCommandsAreCounted) {
  MockRobot::Options options;
  options.refuse = true;
  MockRobot robot(options);
  auto queue = QueueTo(&robot);
  queue->Push(Command("move", 1));
  queue->Close(10.0);
  const CommandQueueStats stats = queue->stats();
  EXPECT_EQ(stats.rejected, 1);
  EXPECT_EQ(stats.sent, 0);
  EXPECT_NE(stats.last_error.find("refused: busy"), std::string::npos) << stats.last_error;
}

TEST(CommandBridge, MapsEventsToCommands) {
  MockRobot robot({});
  ASSERT_TRUE(robot.Start());
  BridgeMapping mapping;
  mapping.target = TargetFor(robot.port());
  BridgeRule rule;
  rule.event = GestureEventType::kStart;
  rule.gesture = "fist";
  rule.command = "stop";
  mapping.rules.push_back(rule);
  std::unique_ptr<CommandBridge> bridge;
  ASSERT_TRUE(CommandBridge::Create(mapping, &bridge).ok());
  GestureEngineEvent event;
  event.type = GestureEventType::kStart;
  event.name = "open";
  EXPECT_FALSE(bridge->OnEvent(event));
  event.name = "fist";
  event.frame = 7;
  EXPECT_TRUE(bridge->OnEvent(event));
  bridge->Close(10.0);
  const std::vector<BridgeCommand> received = robot.received();
  ASSERT_EQ(received.size(), 1u);
  EXPECT_EQ(received[0].name, "stop");
  EXPECT_EQ(received[0].event.name, "fist");
  EXPECT_EQ(received[0].event.frame, 7);
  EXPECT_EQ(bridge->stats().sent, 1);

  mapping.target.port = 0;
  EXPECT_FALSE(CommandBridge::Create(mapping, &bridge).ok());
}

struct OscReceived {
  std::mutex mutex;
  std::string path, types, name, arguments;
  int sequence = 0;
  int count = 0;
};

int OscHandler(const char* path, const char* types, lo_arg** argv, int argc, lo_message, void* user) {
  auto* r = static_cast<OscReceived*>(user);
  std::lock_guard<std::mutex> lock(r->mutex);
  r->path = path;
  r->types = types;
  if (argc == 3 && std::string(types) == "sis") {
    r->name = reinterpret_cast<const char*>(argv[0]);
    std::memcpy(&r->sequence, argv[1], sizeof(int));  // liblo aligns arguments to 4 bytes only
    r->arguments = reinterpret_cast<const char*>(argv[2]);
  }
  ++r->count;
  return 0;
}

TEST(CommandQueue, OscCommandsArrive) {
  lo_server_thread server = lo_server_thread_new_with_proto(nullptr, LO_UDP, nullptr);
  ASSERT_NE(server, nullptr);
  OscReceived received;
  lo_server_thread_add_method(server, nullptr, nullptr, OscHandler, &received);
  lo_server_thread_start(server);
  BridgeTarget target = TargetFor(lo_server_thread_get_port(server));
  target.protocol = BridgeProtocol::kOsc;
  target.osc_address = "/robot/command";
  auto queue = MakeQueue(target);
  EXPECT_EQ(queue->description(), "osc 127.0.0.1:" + std::to_string(target.port) + "/robot/command");
  queue->Push(Command("move", 3));
  queue->Close(10.0);
  for (int i = 0; i < 2000; ++i) {
    {
      std::lock_guard<std::mutex> lock(received.mutex);
      if (received.count > 0) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  lo_server_thread_stop(server);
  lo_server_thread_free(server);
  EXPECT_EQ(queue->stats().sent, 1);
  ASSERT_EQ(received.count, 1);
  EXPECT_EQ(received.path, "/robot/command");
  EXPECT_EQ(received.types, "sis");
  EXPECT_EQ(received.name, "move");
  EXPECT_EQ(received.sequence, 1);
  EXPECT_EQ(received.arguments, "{\"frame\":3}");
}

}  // namespace
}  // namespace gausshand
