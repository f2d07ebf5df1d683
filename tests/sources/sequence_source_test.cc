// The sequence-folder FrameSource: frames in order with their cameras and times, the end
// reported as finished(), and a missing folder or unknown backend as a clear error.
#include <gtest/gtest.h>

#include <memory>

#include "gausshand/io/sequence.h"
#include "gausshand/sources/frame_source.h"
#include "support/test_folder.h"

namespace gausshand {
namespace {

std::string WriteRamp(int frames) {
  const std::string folder = testing_support::FreshTestFolder("sources") + "/seq";
  SequenceInfo info;
  info.fps = 20.0;
  SequenceWriter writer;
  EXPECT_TRUE(writer.Create(folder, info).ok());
  for (int i = 0; i < frames; ++i) {
    DepthImage depth(info.depth_camera().width, info.depth_camera().height, 0.0f);
    depth.at(10, 20) = 0.5f + 0.01f * i;
    EXPECT_TRUE(writer.WriteFrame(i, depth, nullptr, {}).ok());
  }
  EXPECT_TRUE(writer.Finish({}).ok());
  return folder;
}

TEST(SequenceSource, DeliversEveryFrameInOrderThenFinishes) {
  const std::string folder = WriteRamp(3);
  std::unique_ptr<FrameSource> source;
  ASSERT_TRUE(OpenFrameSource(folder, {}, &source).ok());
  EXPECT_EQ(source->depth_camera().width, 320);
  for (int i = 0; i < 3; ++i) {
    ASSERT_FALSE(source->finished());
    Frame frame;
    ASSERT_TRUE(source->Next(&frame).ok());
    EXPECT_EQ(frame.index, i);
    EXPECT_DOUBLE_EQ(frame.time_s, i / 20.0);
    EXPECT_NEAR(frame.depth.at(10, 20), 0.5 + 0.01 * i, 1e-3);
  }
  // finished() turns true in the call that delivers nothing, never with the last frame,
  // so the loop of frame_source.h's header comment tracks every frame.
  EXPECT_FALSE(source->finished());
  EXPECT_EQ(source->end_reason(), "");
  Frame untouched;
  untouched.index = 77;
  ASSERT_TRUE(source->Next(&untouched).ok());
  EXPECT_TRUE(source->finished());
  EXPECT_EQ(source->end_reason(), "end of the sequence");
  EXPECT_EQ(untouched.index, 77);
  ASSERT_TRUE(source->Next(&untouched).ok());
  EXPECT_EQ(untouched.index, 77);
  EXPECT_EQ(source->dropped_frames(), 0);
}

TEST(SequenceSource, TheHeaderLoopTracksEveryFrameAndCloseFinishes) {
  const std::string folder = WriteRamp(4);
  std::unique_ptr<FrameSource> source;
  ASSERT_TRUE(OpenSequenceSource(folder, {}, &source).ok());
  Frame frame;
  Status s;
  int seen = 0;
  while ((s = source->Next(&frame)).ok() && !source->finished()) {
    EXPECT_EQ(frame.index, seen);
    if (++seen == 2) {
      source->Close();
      source->Close();  // idempotent
    }
  }
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(seen, 2);
  EXPECT_EQ(source->end_reason(), "closed");
}

TEST(SequenceSource, MissingFolderAndBadOptionsAreErrors) {
  std::unique_ptr<FrameSource> source;
  const Status missing = OpenFrameSource("/nonexistent/gausshand-seq", {}, &source);
  EXPECT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("/nonexistent/gausshand-seq"), std::string::npos)
      << missing.message();
  FrameSourceOptions bad;
  bad.timeout_s = 0.0;
  EXPECT_FALSE(OpenSequenceSource(WriteRamp(1), bad, &source).ok());
}

}  // namespace
}  // namespace gausshand
