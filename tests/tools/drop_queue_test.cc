// The queue between `gausshand live`'s threads (tools/gausshand/drop_queue.h): a full
// queue drops its oldest entries and keeps the newest; a lossless one makes the producer
// wait and loses nothing; Close() lets the consumer drain and releases a waiting producer.
#include "drop_queue.h"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace gausshand::cli {
namespace {

TEST(DropQueue, FullQueueDropsTheOldestEntries) {
  DropQueue<int> mailbox(1, /*lossless=*/false);
  for (int i = 1; i <= 3; ++i) EXPECT_TRUE(mailbox.Push(i));
  int item = 0;
  ASSERT_TRUE(mailbox.PopFor(std::chrono::milliseconds(0), &item));
  EXPECT_EQ(item, 3);  // the newest frame
  EXPECT_EQ(mailbox.dropped(), 2);
  EXPECT_FALSE(mailbox.PopFor(std::chrono::milliseconds(0), &item));

  DropQueue<int> queue(3, /*lossless=*/false);
  for (int i = 1; i <= 5; ++i) queue.Push(i);
  std::vector<int> got;
  queue.Close();
  EXPECT_FALSE(queue.Push(6));  // closed: discarded
  while (queue.Pop(&item)) got.push_back(item);
  EXPECT_EQ(got, (std::vector<int>{3, 4, 5}));
  EXPECT_EQ(queue.dropped(), 2);
  EXPECT_TRUE(queue.closed_and_empty());
}

TEST(DropQueue, LosslessQueueMakesTheProducerWait) {
  DropQueue<int> queue(1, /*lossless=*/true);
  constexpr int kItems = 500;
  std::thread producer([&] {
    for (int i = 0; i < kItems; ++i) EXPECT_TRUE(queue.Push(i));
    queue.Close();
  });
  std::vector<int> got;
  int item = 0;
  while (queue.Pop(&item)) got.push_back(item);
  producer.join();
  ASSERT_EQ(static_cast<int>(got.size()), kItems);
  for (int i = 0; i < kItems; ++i) EXPECT_EQ(got[i], i);
  EXPECT_EQ(queue.dropped(), 0);
}

TEST(DropQueue, CloseReleasesAWaitingProducer) {
  DropQueue<int> queue(1, /*lossless=*/true);
  ASSERT_TRUE(queue.Push(1));
  bool pushed = true;
  std::thread producer([&] { pushed = queue.Push(2); });  // waits: the queue is full
  queue.Close();
  producer.join();
  EXPECT_FALSE(pushed);
  int item = 0;
  ASSERT_TRUE(queue.Pop(&item));
  EXPECT_EQ(item, 1);
  EXPECT_FALSE(queue.Pop(&item));
}

}  // namespace
}  // namespace gausshand::cli
