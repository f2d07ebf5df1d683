#include "gausshand/io/sequence.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>

#include "gausshand/io/png.h"
#include "io_test_util.h"
#include "support/options_test_util.h"
#include "support/test_camera.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

SequenceInfo TwoCameraInfo() {
  SequenceInfo info;
  info.fps = 25.0;
  Camera depth = PinholeCamera(16, 12, 20.5, 21.25, 8.0, 6.5);
  depth.depth_unit_m = 0.0005;
  Camera color = depth;
  color.name = "cam1";
  color.kind = CameraKind::kColor;
  color.width = 20;
  color.height = 10;
  color.world_from_camera.translate(Eigen::Vector3d(0.05, -0.01, 0.002));
  color.world_from_camera.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0, 1, 0)));
  info.cameras = {depth, color};
  info.frame_patterns = {DefaultFramePattern(depth), DefaultFramePattern(color)};
  info.handedness = "left";
  return info;
}

GroundTruthFrame MakeGt(int frame) {
  GroundTruthFrame f;
  f.frame = frame;
  GroundTruthHand hand;
  hand.handedness = "left";
  for (int k = 0; k < kNumJoints; ++k) hand.joints[k] = Eigen::Vector3d(0.01 * k, -0.002 * k + frame * 1e-3, 0.4 + 1e-4 * k);
  if (frame % 2 == 0) {
    hand.has_dofs = true;
    for (int d = 0; d < kNumDofs; ++d) hand.dofs[d] = 0.1 * d - frame;
  }
  f.hands.push_back(hand);
  if (frame == 1) f.gesture = "open";
  if (frame == 2) f.gesture = "";  // labelled: no gesture
  return f;
}

// Writes a 3-frame sequence with labels, colour and ground truth.
void WriteSequence(const std::string& folder, const SequenceInfo& info) {
  SequenceWriter writer;
  ASSERT_TRUE(writer.Create(folder, info).ok());
  std::vector<GroundTruthFrame> gt;
  for (int i = 0; i < 3; ++i) {
    DepthImage depth(16, 12, 0.0f);
    for (int p = 0; p < 16 * 12; ++p) depth.data[p] = static_cast<float>((p + 100 * i) * 0.0005);
    LabelImage labels(16, 12, static_cast<uint8_t>(i));
    ColorImage color(20, 10);
    color.at(3, 4) = Rgb{static_cast<uint8_t>(i), 2, 3};
    const Status s = writer.WriteFrame(i, depth, &labels, {color});
    ASSERT_TRUE(s.ok()) << s.message();
    gt.push_back(MakeGt(i));
  }
  const Status s = writer.Finish(gt);
  ASSERT_TRUE(s.ok()) << s.message();
}

TEST(FramePattern, FormatsPlaceholders) {
  std::string out;
  ASSERT_TRUE(FormatFramePattern("depth/{:06d}.png", 42, &out).ok());
  EXPECT_EQ(out, "depth/000042.png");
  ASSERT_TRUE(FormatFramePattern("{}.png", 1234567, &out).ok());
  EXPECT_EQ(out, "1234567.png");
  ASSERT_TRUE(FormatFramePattern("f{:d}", 7, &out).ok());
  EXPECT_EQ(out, "f7");
  ASSERT_TRUE(FormatFramePattern("a{:4d}b", 7, &out).ok());
  EXPECT_EQ(out, "a   7b");
  ASSERT_TRUE(FormatFramePattern("{{x}}/{:03d}", 1234, &out).ok());
  EXPECT_EQ(out, "{x}/1234");
  EXPECT_FALSE(FormatFramePattern("depth.png", 1, &out).ok());
  EXPECT_FALSE(FormatFramePattern("{}{}", 1, &out).ok());
  EXPECT_FALSE(FormatFramePattern("{:06x}", 1, &out).ok());
  EXPECT_FALSE(FormatFramePattern("{:06d", 1, &out).ok());
}

TEST(Sequence, RoundTrip) {
  TempFolder tmp;
  const SequenceInfo info = TwoCameraInfo();
  WriteSequence(tmp.path(), info);
  SequenceReader reader;
  Status s = reader.Open(tmp.path());
  ASSERT_TRUE(s.ok()) << s.message();
  const SequenceInfo& back = reader.info();
  EXPECT_EQ(back.frame_count, 3);
  EXPECT_EQ(back.fps, 25.0);
  EXPECT_EQ(back.handedness, "left");
  ASSERT_EQ(back.cameras.size(), 2u);
  for (size_t c = 0; c < 2; ++c) {
    EXPECT_EQ(back.cameras[c].name, info.cameras[c].name);
    EXPECT_EQ(back.cameras[c].kind, info.cameras[c].kind);
    EXPECT_EQ(back.cameras[c].width, info.cameras[c].width);
    EXPECT_EQ(back.cameras[c].fx, info.cameras[c].fx);
    EXPECT_EQ(back.cameras[c].fy, info.cameras[c].fy);
    EXPECT_EQ(back.cameras[c].cx, info.cameras[c].cx);
    EXPECT_EQ(back.cameras[c].cy, info.cameras[c].cy);
    EXPECT_TRUE(back.cameras[c].world_from_camera.matrix().isApprox(info.cameras[c].world_from_camera.matrix(), 1e-15));
    EXPECT_EQ(back.frame_patterns[c], info.frame_patterns[c]);
  }
  EXPECT_EQ(back.cameras[0].depth_unit_m, 0.0005);
  EXPECT_EQ(back.frame_patterns[1], "color/cam1/{:06d}.png");
  EXPECT_TRUE(std::filesystem::exists(tmp / "color/cam1/000002.png"));
  // No depth_unit_m on colour cameras.
  const std::string text = ReadText(tmp / "sequence.json");
  EXPECT_EQ(text.find("depth_unit_m"), text.rfind("depth_unit_m"));

  Frame frame;
  s = reader.ReadFrame(2, &frame);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(frame.index, 2);
  EXPECT_DOUBLE_EQ(frame.time_s, 2 / 25.0);
  EXPECT_EQ(frame.depth.width, 16);
  EXPECT_NEAR(frame.depth.at(5, 1), (21 + 200) * 0.0005, 1e-7);
  ASSERT_EQ(frame.color_views.size(), 1u);
  EXPECT_EQ(frame.color_views[0].camera.name, "cam1");
  EXPECT_EQ(frame.color_views[0].image.at(3, 4).r, 2);
  EXPECT_TRUE(frame.Validate().ok());

  ASSERT_TRUE(reader.HasLabels());
  LabelImage labels;
  ASSERT_TRUE(reader.ReadLabels(1, &labels).ok());
  EXPECT_EQ(labels.at(0, 0), 1);

  ASSERT_TRUE(reader.HasGroundTruth());
  std::vector<GroundTruthFrame> gt;
  s = reader.ReadGroundTruth(&gt);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(gt.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const GroundTruthFrame expected = MakeGt(i);
    EXPECT_EQ(gt[i].frame, i);
    EXPECT_EQ(gt[i].gesture, expected.gesture);
    ASSERT_EQ(gt[i].hands.size(), 1u);
    EXPECT_EQ(gt[i].hands[0].handedness, "left");
    EXPECT_EQ(gt[i].hands[0].has_dofs, expected.hands[0].has_dofs);
    for (int k = 0; k < kNumJoints; ++k) EXPECT_EQ(gt[i].hands[0].joints[k], expected.hands[0].joints[k]);
    if (expected.hands[0].has_dofs) {
      EXPECT_EQ(gt[i].hands[0].dofs, expected.hands[0].dofs);
    }
  }
  EXPECT_FALSE(reader.ReadFrame(3, &frame).ok());
}

TEST(Sequence, RewritingShorterRemovesStaleFrames) {
  TempFolder tmp;
  WriteSequence(tmp.path(), TwoCameraInfo());
  SequenceWriter writer;
  ASSERT_TRUE(writer.Create(tmp.path(), TwoCameraInfo()).ok());
  EXPECT_FALSE(std::filesystem::exists(tmp / "sequence.json"));  // unfinished
  ASSERT_TRUE(writer.WriteFrame(0, DepthImage(16, 12, 0.5f), nullptr, {ColorImage(20, 10)}).ok());
  ASSERT_TRUE(writer.Finish({}).ok());
  SequenceReader reader;
  const Status s = reader.Open(tmp.path());
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(reader.frame_count(), 1);
  EXPECT_FALSE(reader.HasGroundTruth());
}

TEST(Sequence, WriterChecksSizesAndGaps) {
  TempFolder tmp;
  SequenceWriter writer;
  ASSERT_TRUE(writer.Create(tmp.path(), TwoCameraInfo()).ok());
  EXPECT_FALSE(writer.WriteFrame(0, DepthImage(15, 12, 0.5f), nullptr, {ColorImage(20, 10)}).ok());
  EXPECT_FALSE(writer.WriteFrame(0, DepthImage(16, 12, 0.5f), nullptr, {}).ok());
  ASSERT_TRUE(writer.WriteFrame(1, DepthImage(16, 12, 0.5f), nullptr, {ColorImage(20, 10)}).ok());
  const Status s = writer.Finish({});
  ExpectErrorMentions(s, {"frame 0 was never written"});
  SequenceInfo bad = TwoCameraInfo();
  bad.fps = -1;
  ExpectErrorMentions(writer.Create(tmp.path(), bad), {"sequence.json", "fps"});
}

// A minimal valid sequence.json with one 4x3 depth frame, to be broken by the tests below.
std::string ValidJson() {
  return R"({"format": "gausshand.sequence", "version": 1, "fps": 30.0, "frame_count": 1,
  "cameras": [{"name": "depth", "kind": "depth", "width": 4, "height": 3, "fx": 5.0,
  "fy": 5.0, "cx": 2.0, "cy": 1.5, "depth_unit_m": 0.001,
  "world_from_camera": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1], "frames": "depth/{:06d}.png"}],
  "handedness": "right"})";
}

class MalformedSequence : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::create_directories(tmp_ / "depth");
    ASSERT_TRUE(WriteDepthPng(tmp_ / "depth/000000.png", DepthImage(4, 3, 0.4f), 0.001).ok());
    WriteText(tmp_ / "sequence.json", ValidJson());
    SequenceReader reader;
    const Status s = reader.Open(tmp_.path());
    ASSERT_TRUE(s.ok()) << s.message();
  }
  Status OpenWith(const std::string& from, const std::string& to) {
    std::string text = ValidJson();
    const size_t pos = text.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    if (pos != std::string::npos) text.replace(pos, from.size(), to);
    WriteText(tmp_ / "sequence.json", text);
    SequenceReader reader;
    return reader.Open(tmp_.path());
  }
  TempFolder tmp_;
};

TEST_F(MalformedSequence, MissingSequenceJson) {
  std::filesystem::remove(tmp_ / "sequence.json");
  SequenceReader reader;
  ExpectErrorMentions(reader.Open(tmp_.path()), {tmp_ / "sequence.json", "missing"});
  ExpectErrorMentions(reader.Open(tmp_ / "nope"), {"nope", "not found"});
}

TEST_F(MalformedSequence, WrongFormat) {
  ExpectErrorMentions(OpenWith("gausshand.sequence", "something.else"), {"sequence.json", "format"});
  ExpectErrorMentions(OpenWith(R"("format": "gausshand.sequence", )", ""), {"sequence.json", "format", "missing"});
  ExpectErrorMentions(OpenWith(R"("version": 1)", R"("version": 7)"), {"sequence.json", "version"});
}

TEST_F(MalformedSequence, NegativeFps) {
  ExpectErrorMentions(OpenWith(R"("fps": 30.0)", R"("fps": -30.0)"), {"sequence.json", "fps"});
  ExpectErrorMentions(OpenWith(R"("fps": 30.0)", R"("fps": "fast")"), {"sequence.json", "fps", "number"});
}

TEST_F(MalformedSequence, MissingCameraFields) {
  ExpectErrorMentions(OpenWith(R"("fx": 5.0,)", ""), {"sequence.json", "cameras[0].fx", "missing"});
  ExpectErrorMentions(OpenWith(R"("depth_unit_m": 0.001,)", ""), {"cameras[0].depth_unit_m", "missing"});
  ExpectErrorMentions(OpenWith(R"("kind": "depth")", R"("kind": "ir")"), {"cameras[0].kind"});
  ExpectErrorMentions(OpenWith(R"("width": 4)", R"("width": 0)"), {"cameras[0].width"});
  ExpectErrorMentions(OpenWith(R"("fy": 5.0)", R"("fy": -5.0)"), {"cameras[0].fy", "positive"});
  ExpectErrorMentions(OpenWith("0,0,0,1]", "0,0,2,1]"), {"cameras[0].world_from_camera"});
  ExpectErrorMentions(OpenWith("[1,0,0,0,", "[2,0,0,0,"), {"cameras[0].world_from_camera", "rigid"});
  ExpectErrorMentions(OpenWith("depth/{:06d}.png", "depth/frame.png"), {"cameras[0].frames"});
  ExpectErrorMentions(OpenWith(R"("handedness": "right")", R"("handedness": "both")"), {"handedness"});
}

TEST_F(MalformedSequence, FrameCountMismatch) {
  ExpectErrorMentions(OpenWith(R"("frame_count": 1)", R"("frame_count": 2)"),
                      {"sequence.json", "frame_count", "000001.png", "missing"});
  ASSERT_TRUE(WriteDepthPng(tmp_ / "depth/000001.png", DepthImage(4, 3, 0.4f), 0.001).ok());
  ExpectErrorMentions(OpenWith("{", "{"), {"frame_count", "000001.png", "exists"});
  ExpectErrorMentions(OpenWith(R"("frame_count": 1)", R"("frame_count": -1)"), {"frame_count"});
}

TEST_F(MalformedSequence, NanAndBrokenJson) {
  ExpectErrorMentions(OpenWith(R"("fps": 30.0)", R"("fps": NaN)"), {"sequence.json", "invalid JSON"});
  ExpectErrorMentions(OpenWith(R"("cx": 2.0)", R"("cx": 1e999)"), {"sequence.json"});
  ExpectErrorMentions(OpenWith("}],", "],"), {"sequence.json", "invalid JSON"});
}

TEST_F(MalformedSequence, BadFrameFilesAreReportedOnRead) {
  SequenceReader reader;
  ASSERT_TRUE(reader.Open(tmp_.path()).ok());
  Frame frame;
  ASSERT_TRUE(reader.ReadFrame(0, &frame).ok());
  EXPECT_NEAR(frame.depth.at(3, 2), 0.4, 1e-6);
  // An 8-bit PNG in place of the depth frame.
  ASSERT_TRUE(WriteLabelPng(tmp_ / "depth/000000.png", LabelImage(4, 3, 9)).ok());
  ExpectErrorMentions(reader.ReadFrame(0, &frame), {"depth/000000.png", "8-bit"});
  // Wrong size.
  ASSERT_TRUE(WriteDepthPng(tmp_ / "depth/000000.png", DepthImage(5, 3, 0.4f), 0.001).ok());
  ExpectErrorMentions(reader.ReadFrame(0, &frame), {"depth/000000.png", "expected 4x3"});
  // Truncated.
  ASSERT_TRUE(WriteDepthPng(tmp_ / "depth/000000.png", DepthImage(4, 3, 0.4f), 0.001).ok());
  const std::string bytes = ReadText(tmp_ / "depth/000000.png");
  WriteText(tmp_ / "depth/000000.png", bytes.substr(0, bytes.size() - 10));
  ExpectErrorMentions(reader.ReadFrame(0, &frame), {"depth/000000.png", "truncated"});
}

TEST_F(MalformedSequence, GroundTruthErrorsNameLineAndField) {
  SequenceReader reader;
  ASSERT_TRUE(reader.Open(tmp_.path()).ok());
  std::vector<GroundTruthFrame> gt;
  WriteText(tmp_ / "groundtruth.jsonl", R"({"frame": 0, "hands": [{"handedness": "right", "joints": [[0,0,0.5]]}]})" "\n");
  ExpectErrorMentions(reader.ReadGroundTruth(&gt), {"groundtruth.jsonl:1", "hands[0].joints", "26 entries"});
  WriteText(tmp_ / "groundtruth.jsonl", R"({"frame": 0, "hands": []})" "\n" R"({"frame": 1, "hands": []})" "\n");
  ExpectErrorMentions(reader.ReadGroundTruth(&gt), {"groundtruth.jsonl", "2 frames", "frame_count is 1"});
  WriteText(tmp_ / "groundtruth.jsonl", R"({"frame": 3, "hands": []})" "\n");
  ExpectErrorMentions(reader.ReadGroundTruth(&gt), {"groundtruth.jsonl:1", "frame", "expected 0"});
  WriteText(tmp_ / "groundtruth.jsonl", R"({"frame": 0, "hands": [], "gesture": 5})" "\n");
  ExpectErrorMentions(reader.ReadGroundTruth(&gt), {"groundtruth.jsonl:1", "gesture"});
  WriteText(tmp_ / "groundtruth.jsonl", R"({"frame": 0, "hands": [{"joints": NaN}]})" "\n");
  ExpectErrorMentions(reader.ReadGroundTruth(&gt), {"groundtruth.jsonl:1", "invalid JSON"});
}

TEST(GroundTruth, WriterRejectsNonFinite) {
  TempFolder tmp;
  GroundTruthFrame f = MakeGt(0);
  f.hands[0].joints[4].y() = std::nan("");
  ExpectErrorMentions(WriteGroundTruthJsonl(tmp / "gt.jsonl", {f}), {"gt.jsonl", "joints"});
  EXPECT_FALSE(std::filesystem::exists(tmp / "gt.jsonl"));
}

TEST(WrapDepth, NaturalOrderCopyAndSymlink) {
  TempFolder tmp;
  std::filesystem::create_directories(tmp / "rec");
  // Values 1000, 2000, 3000 units of 0.1 mm, named so that text order differs.
  const std::pair<const char*, float> files[] = {{"10.png", 0.3f}, {"2.png", 0.2f}, {"1.png", 0.1f}};
  for (const auto& [name, metres] : files)
    ASSERT_TRUE(WriteDepthPng(tmp / (std::string("rec/") + name), DepthImage(8, 6, metres), 0.0001).ok());
  WriteText(tmp / "rec/notes.txt", "ignored");
  WrapDepthOptions options;
  options.camera.width = 8;
  options.camera.height = 6;
  options.camera.depth_unit_m = 0.0001;
  options.fps = 15;
  for (bool symlink : {false, true}) {
    options.symlink = symlink;
    const std::string out = tmp / (symlink ? "linked" : "copied");
    int n = 0;
    Status s = WrapDepthFolder(tmp / "rec", options, out, &n);
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(n, 3);
    EXPECT_EQ(std::filesystem::is_symlink(out + "/depth/000000.png"), symlink);
    SequenceReader reader;
    s = reader.Open(out);
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(reader.info().fps, 15.0);
    EXPECT_EQ(reader.info().handedness, "unknown");
    for (int i = 0; i < 3; ++i) {
      DepthImage depth;
      ASSERT_TRUE(reader.ReadDepth(i, &depth).ok());
      EXPECT_NEAR(depth.at(4, 3), 0.1 * (i + 1), 1e-6) << i;
    }
  }
  // An 8-bit PNG among the frames is named in the error.
  ASSERT_TRUE(WriteLabelPng(tmp / "rec/5.png", LabelImage(8, 6, 1)).ok());
  ExpectErrorMentions(WrapDepthFolder(tmp / "rec", options, tmp / "bad"), {"5.png", "8-bit"});
  ExpectErrorMentions(WrapDepthFolder(tmp / "none", options, tmp / "bad"), {"none", "not found"});
}

// The SR305 recording in ../shared/data: 0.125 mm depth units, wrapped as a sequence.
TEST(Sr305, WrapAndReadInMetres) {
  const std::string input = testing_support::SharedDataDir() + "/depth/sr305-open-palm";
  if (!std::filesystem::is_directory(input)) GTEST_SKIP() << "shared data absent: " << input;
  TempFolder tmp;
  WrapDepthOptions options;
  options.camera = PinholeCamera(640, 480, 476.007, 476.007, 313.683, 242.755);
  options.camera.depth_unit_m = 0.000125;
  options.handedness = "right";
  int n = 0;
  Status s = WrapDepthFolder(input, options, tmp / "sr305", &n);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(n, 8);
  SequenceReader reader;
  s = reader.Open(tmp / "sr305");
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(reader.frame_count(), 8);
  EXPECT_EQ(reader.info().depth_camera().depth_unit_m, 0.000125);
  // Natural order: 30.png first, 170.png last (byte-identical copies).
  EXPECT_EQ(ReadText(tmp / "sr305/depth/000000.png"), ReadText(input + "/30.png"));
  EXPECT_EQ(ReadText(tmp / "sr305/depth/000007.png"), ReadText(input + "/170.png"));
  for (int i = 0; i < 8; ++i) {
    Frame frame;
    s = reader.ReadFrame(i, &frame);
    ASSERT_TRUE(s.ok()) << s.message();
    // Measured on these frames: the hand (nearest 1 % of valid pixels) is at 0.48-0.59 m,
    // the median valid pixel at 0.66-0.80 m, nothing beyond the SR305's 1.5 m range. With a
    // wrong unit (e.g. 1 mm) every figure would be 8 times larger.
    std::vector<float> valid;
    for (float d : frame.depth.data)
      if (d > 0) valid.push_back(d);
    ASSERT_GT(valid.size(), 50000u) << "frame " << i;
    std::sort(valid.begin(), valid.end());
    const float p1 = valid[valid.size() / 100];
    const float median = valid[valid.size() / 2];
    EXPECT_GT(p1, 0.3f) << "frame " << i;
    EXPECT_LT(p1, 0.65f) << "frame " << i;
    EXPECT_GT(median, 0.5f) << "frame " << i;
    EXPECT_LT(median, 0.9f) << "frame " << i;
    EXPECT_LT(valid.back(), 1.5f) << "frame " << i;
    // Values lie on the 0.125 mm grid.
    EXPECT_NEAR(std::fmod(median / 0.000125 + 0.5, 1.0), 0.5, 1e-2);
  }
  // Wrong intrinsics size is caught with the file named.
  options.camera.width = 320;
  options.camera.height = 240;
  s = WrapDepthFolder(input, options, tmp / "bad");
  ExpectErrorMentions(s, {"30.png", "expected 320x240"});
}

TEST(WrapDepth, OptionsAreValidated) {
  WrapDepthOptions good;
  std::string error;
  EXPECT_TRUE(good.IsValid(&error)) << error;
  struct Case {
    const char* field;
    std::function<void(WrapDepthOptions*)> mutate;
  };
  const std::vector<Case> cases = {
      {"camera", [](WrapDepthOptions* o) { o->camera.kind = CameraKind::kColor; }},
      {"f", [](WrapDepthOptions* o) { o->camera.fx = 0; }},
      {"fps", [](WrapDepthOptions* o) { o->fps = 0; }},
      {"fps", [](WrapDepthOptions* o) { o->fps = std::nan(""); }},
      {"handedness", [](WrapDepthOptions* o) { o->handedness = "both"; }},
  };
  for (const Case& c : cases) {
    ExpectInvalidField(WrapDepthOptions(), [&c](WrapDepthOptions& o) { c.mutate(&o); }, c.field);
    WrapDepthOptions options;
    c.mutate(&options);
    int n = 0;
    const Status s = WrapDepthFolder("/nonexistent", options, "/nonexistent/out", &n);
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.message().find("wrap options: "), std::string::npos) << s.message();
  }
}

}  // namespace
}  // namespace gausshand
